#pragma once

#include "BlockBitSet.h"
#include "LinearBits.h"
#include "RayKernels.h"
#include "ThreadArena.h"

#include <tbb/enumerable_thread_specific.h>

#include <atomic>
#include <cstddef>
#include <optional>

namespace rangemap::detail {

/// Where the walkers of one scan on several threads mark their free voxels: when the box is
/// small enough for a copy per thread to cost less than setting every new bit with an atomic
/// OR (a full barrier on x86), the first thread to mark has the shared set to itself and every
/// other thread a bit set of its own over the same box, united into the shared one at the end
/// (on 2 threads one copy to clear and unite per scan, not two); otherwise all mark the shared
/// set. On one thread the shared set is the walker's alone.
class ThreadBits {
 public:
  /// Up to this size (8 MB) each thread keeps a copy: at 2 cm most TUM frames' boxes (1.5 to
  /// 2 MB) were above the 1 MB once allowed, and their walkers spent more on atomic ORs than the
  /// copies' clearing and uniting cost.
  static constexpr std::size_t kMaxOwnWords = std::size_t{1} << 20;
  /// A sparse set's copy holds a 4-byte slot per block and the blocks its thread crosses: up to
  /// 2^22 blocks (16 MB of slots) it costs a LiDAR scan less than atomic ORs into shared blocks.
  static constexpr std::size_t kMaxOwnSparseBlocks = std::size_t{1} << 22;

  /// `threads` as parallelFor takes it; `shared` may be null (nothing to mark into). With
  /// `others_write_shared` (code besides the walkers sets bits in `shared` meanwhile, with atomic
  /// ORs) no thread has it to itself: every thread that marks takes a copy.
  ThreadBits(BlockBitSet* shared, int threads, bool others_write_shared = false)
      : shared_(shared),
        threads_(threads),
        own_(workerCount(threads) > 1 && shared && worthCopying(*shared)),
        sharing_(own_ || workerCount(threads) == 1 ? BitSetSharing::exclusive : BitSetSharing::shared),
        shared_taken_(others_write_shared) {}

  /// The set the calling thread marks into, and who else writes it meanwhile.
  BlockBitSet* local() {
    if (!own_) return shared_;
    ThreadSet& mine = copies_.local();
    if (!mine.chosen) {
      mine.chosen = true;
      mine.marks_shared = !shared_taken_.exchange(true, std::memory_order_relaxed);
      if (!mine.marks_shared) mine.copy.emplace(shared_->voxelMin(), shared_->voxelMax());
    }
    return mine.marks_shared ? shared_ : &*mine.copy;
  }
  BitSetSharing sharing() const { return sharing_; }

  /// Unites the threads' copies into the shared set (in parallel over its blocks). Call once,
  /// after all marking.
  void unite() {
    if (!own_) return;
    parallelFor(threads_, shared_->blockCount(), kUniteGrain, [&](const tbb::blocked_range<std::size_t>& blocks) {
      for (const ThreadSet& mine : copies_) {
        if (mine.copy) shared_->uniteBlocks(*mine.copy, blocks.begin(), blocks.end());
      }
    });
  }

 private:
  static constexpr std::size_t kUniteGrain = std::size_t{1} << 11;  // blocks (16384 words) per task
  static bool worthCopying(const BlockBitSet& set) {
    return set.dense() ? set.denseWordCount() <= kMaxOwnWords : set.blockCount() <= kMaxOwnSparseBlocks;
  }

  /// A thread's set: the shared one, or a copy of its own once the shared one was taken.
  struct ThreadSet {
    bool chosen = false, marks_shared = false;
    std::optional<BlockBitSet> copy;
  };

  BlockBitSet* shared_;
  int threads_;
  bool own_;
  BitSetSharing sharing_;
  std::atomic<bool> shared_taken_;
  tbb::enumerable_thread_specific<ThreadSet> copies_;
};

/// The OctoMap walker's raster-order bits (LinearBits, see markRayKeys) of one scan: one per
/// thread that walks, made like the dense shared set and united into it at the end. Being each
/// thread's own, they take no atomic write; what the walker still marks in the shared set
/// itself (each batch's first voxel, the few walks stepped by key) takes atomic ORs when
/// several threads walk.
class ThreadLinearBits {
 public:
  ThreadLinearBits(BlockBitSet& shared, int threads) : shared_(shared), threads_(threads) {}

  LinearBits* local() {
    std::optional<LinearBits>& mine = bits_.local();
    if (!mine) mine.emplace(shared_);
    return &*mine;
  }
  /// Who else writes the shared set while a thread walks.
  BitSetSharing sharing() const { return workerCount(threads_) == 1 ? BitSetSharing::exclusive : BitSetSharing::shared; }

  /// Unites every thread's bits into the shared set (in parallel over its blocks). Call once,
  /// after all marking.
  void unite() {
    parallelFor(threads_, shared_.blockCount(), kUniteGrain, [&](const tbb::blocked_range<std::size_t>& blocks) {
      for (const std::optional<LinearBits>& mine : bits_) {
        if (mine) mine->unite(shared_, blocks.begin(), blocks.end());
      }
    });
  }

 private:
  static constexpr std::size_t kUniteGrain = std::size_t{1} << 9;  // blocks (4096 words) per task

  BlockBitSet& shared_;
  int threads_;
  tbb::enumerable_thread_specific<std::optional<LinearBits>> bits_;
};

/// Where one scan's OctoMap walks mark their free voxels, thread by thread: with the vector
/// walker on a dense set (walksInLinearBits), each thread's LinearBits beside the shared set;
/// otherwise ThreadBits.
class FreeVoxelMarks {
 public:
  FreeVoxelMarks(BlockBitSet* shared, int threads) : shared_(shared) {
    if (shared && walksInLinearBits(*shared)) {
      linear_.emplace(*shared, threads);
    } else {
      bits_.emplace(shared, threads);
    }
  }

  /// markRayKeys' free, sharing and linear for the calling thread.
  struct Local {
    BlockBitSet* free;
    BitSetSharing sharing;
    LinearBits* linear;
  };
  Local local() {
    if (linear_) return {shared_, linear_->sharing(), linear_->local()};
    return {bits_->local(), bits_->sharing(), nullptr};
  }

  /// Puts every thread's marks into the shared set. Call once, after all marking.
  void unite() {
    if (linear_) {
      linear_->unite();
    } else {
      bits_->unite();
    }
  }

 private:
  BlockBitSet* shared_;
  std::optional<ThreadLinearBits> linear_;
  std::optional<ThreadBits> bits_;
};

}  // namespace rangemap::detail
