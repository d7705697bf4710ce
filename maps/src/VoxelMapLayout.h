#pragma once

#include "BlockBitSet.h"

#include <rangemap/maps/VoxelMap.h>

#include <cstdint>

namespace rangemap::detail {

// A map block and a bit-set block share one layout, so that updates go block to block.
static_assert(BlockBitSet::kBits == VoxelMap::kBlockBits);

/// The offset of a voxel in its block (x | y << 3 | z << 6).
inline int localOffset(const VoxelIndex& v) { return BlockBitSet::localIndex(v); }

/// Calls visit(i) for every set bit i of a block's words.
template <class Visit>
void forEachBit(const std::uint64_t* words, Visit&& visit) {
  for (int w = 0; w < BlockBitSet::kWordsPerBlock; ++w) {
    for (std::uint64_t bits = words[w]; bits; bits &= bits - 1) visit(64 * w + __builtin_ctzll(bits));
  }
}

}  // namespace rangemap::detail
