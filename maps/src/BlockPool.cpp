#include "BlockPool.h"

#include <sys/mman.h>

#include <cstdlib>
#include <new>

namespace rangemap::detail {
namespace {

constexpr std::size_t kSlotAlignment = 64;  // a cache line

std::size_t slotSizeFor(std::size_t bytes) { return (bytes + kSlotAlignment - 1) / kSlotAlignment * kSlotAlignment; }

}  // namespace

BlockPool::~BlockPool() {
  for (void* chunk : chunks_) std::free(chunk);
}

void* BlockPool::allocate(std::size_t bytes) {
  std::lock_guard lock(mutex_);
  if (slot_bytes_ == 0 && bytes <= kChunkBytes / 8) slot_bytes_ = slotSizeFor(bytes);
  if (slotSizeFor(bytes) != slot_bytes_) return ::operator new(bytes);
  if (!free_.empty()) {
    void* p = free_.back();
    free_.pop_back();
    return p;
  }
  if (std::size_t(end_ - next_) < slot_bytes_) {
    chunks_.reserve(chunks_.size() + 1);
    void* chunk = std::aligned_alloc(kChunkBytes, kChunkBytes);
    if (!chunk) throw std::bad_alloc();
    chunks_.push_back(chunk);
    (void)madvise(chunk, kChunkBytes, MADV_HUGEPAGE);  // a hint: without huge pages it is 4 KiB pages as before
    next_ = static_cast<std::byte*>(chunk);
    end_ = next_ + kChunkBytes;
  }
  void* p = next_;
  next_ += slot_bytes_;
  return p;
}

void BlockPool::deallocate(void* p, std::size_t bytes) noexcept {
  std::lock_guard lock(mutex_);
  if (slotSizeFor(bytes) != slot_bytes_) {
    ::operator delete(p);
    return;
  }
  try {
    free_.push_back(p);
  } catch (...) {  // no memory to remember the slot by: it stays unused until the pool dies
  }
}

}  // namespace rangemap::detail
