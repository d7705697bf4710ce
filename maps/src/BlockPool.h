#pragma once

#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

namespace rangemap::detail {

/// Memory for VoxelMap's blocks, carved from 2 MiB chunks that ask the kernel for transparent
/// huge pages: a LiDAR map allocates tens of thousands of blocks, and one page fault per
/// 4 KiB page (each first write to one) cost a quarter of KITTI's map-build. Freed slots are reused;
/// chunks go back when the pool dies. Thread-safe (a snapshot may free its blocks on a reader's
/// thread), and kept alive by every block it holds (PoolAllocator), so blocks may outlive the map.
class BlockPool {
 public:
  BlockPool() = default;
  BlockPool(const BlockPool&) = delete;
  BlockPool& operator=(const BlockPool&) = delete;
  ~BlockPool();

  /// `bytes` of memory aligned for any block; the first size asked fixes the slot size, and
  /// other sizes come from operator new.
  void* allocate(std::size_t bytes);
  void deallocate(void* p, std::size_t bytes) noexcept;

 private:
  static constexpr std::size_t kChunkBytes = std::size_t{2} << 20;  // one huge page

  std::mutex mutex_;
  std::size_t slot_bytes_ = 0;
  std::vector<void*> chunks_;
  std::vector<void*> free_;
  std::byte* next_ = nullptr;
  std::byte* end_ = nullptr;
};

/// The allocator std::allocate_shared takes to place a block (with its control block) in a pool.
template <class T>
struct PoolAllocator {
  using value_type = T;

  explicit PoolAllocator(std::shared_ptr<BlockPool> p) : pool(std::move(p)) {}
  template <class U>
  PoolAllocator(const PoolAllocator<U>& other) : pool(other.pool) {}  // NOLINT(google-explicit-constructor): rebinding

  T* allocate(std::size_t n) { return static_cast<T*>(pool->allocate(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) noexcept { pool->deallocate(p, n * sizeof(T)); }
  template <class U>
  bool operator==(const PoolAllocator<U>& other) const {
    return pool == other.pool;
  }

  std::shared_ptr<BlockPool> pool;
};

}  // namespace rangemap::detail
