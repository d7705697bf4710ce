#pragma once

#include "BlockBitSet.h"
#include "RayKernels.h"
#include "ThreadArena.h"

#include <tbb/enumerable_thread_specific.h>

#include <cstddef>
#include <optional>

namespace rangemap::detail {

/// Where the walkers of one scan on several threads mark their free voxels: into bit sets of
/// each thread's own over the shared set's box, united into it at the end, when the box is
/// small enough for a copy per thread to cost less than setting every new bit with an atomic
/// OR (a full barrier on x86); into the shared set otherwise. On one thread the shared set is
/// the walker's alone.
class ThreadBits {
 public:
  /// Up to this size (8 MB) each thread keeps a copy: at 2 cm most TUM frames' boxes (1.5 to
  /// 2 MB) were above the 1 MB once allowed, and their walkers spent more on atomic ORs than the
  /// copies' clearing and uniting cost.
  static constexpr std::size_t kMaxOwnWords = std::size_t{1} << 20;
  /// A sparse set's copy holds a 4-byte slot per block and the blocks its thread crosses: up to
  /// 2^22 blocks (16 MB of slots) it costs a LiDAR scan less than atomic ORs into shared blocks.
  static constexpr std::size_t kMaxOwnSparseBlocks = std::size_t{1} << 22;

  /// `threads` as parallelFor takes it; `shared` may be null (nothing to mark into).
  ThreadBits(BlockBitSet* shared, int threads)
      : shared_(shared),
        threads_(threads),
        own_(workers(threads) > 1 && shared && worthCopying(*shared)),
        sharing_(own_ || workers(threads) == 1 ? BitSetSharing::exclusive : BitSetSharing::shared) {}

  /// The set the calling thread marks into, and who else writes it meanwhile.
  BlockBitSet* local() {
    if (!own_) return shared_;
    std::optional<BlockBitSet>& mine = copies_.local();
    if (!mine) mine.emplace(shared_->voxelMin(), shared_->voxelMax());
    return &*mine;
  }
  BitSetSharing sharing() const { return sharing_; }

  /// Unites the threads' copies into the shared set (in parallel over its blocks). Call once,
  /// after all marking.
  void unite() {
    if (!own_) return;
    parallelFor(threads_, shared_->blockCount(), kUniteGrain, [&](const tbb::blocked_range<std::size_t>& blocks) {
      for (const std::optional<BlockBitSet>& mine : copies_) {
        if (mine) shared_->uniteBlocks(*mine, blocks.begin(), blocks.end());
      }
    });
  }

 private:
  static constexpr std::size_t kUniteGrain = std::size_t{1} << 11;  // blocks (16384 words) per task
  static bool worthCopying(const BlockBitSet& set) {
    return set.dense() ? set.denseWordCount() <= kMaxOwnWords : set.blockCount() <= kMaxOwnSparseBlocks;
  }
  static int workers(int threads) { return threads > 0 ? threads : tbb::this_task_arena::max_concurrency(); }

  BlockBitSet* shared_;
  int threads_;
  bool own_;
  BitSetSharing sharing_;
  tbb::enumerable_thread_specific<std::optional<BlockBitSet>> copies_;
};

}  // namespace rangemap::detail
