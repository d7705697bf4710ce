#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace rangemap {

/// What one ray-cast insertion does to a VoxelMap, recorded (VoxelMap::traceScan) so that it can
/// be applied later, or again into some blocks only, without tracing the scan again: exact
/// re-mapping keeps one per scan. About 140 bytes per block the scan reaches.
struct ScanUpdates {
  /// One block's updates: voxel i (x | y << 3 | z << 6) is free when bit i of `free` is set,
  /// occupied when bit i of `occupied` is (never both).
  struct Block {
    std::uint64_t key = 0;  ///< the block's packed index, as the map keys its blocks
    std::array<std::uint64_t, 8> free{}, occupied{};
    /// The log-odds update of each occupied voxel, in bit order, when they are not all the
    /// map's plain hit (range_uncertainty bands); empty otherwise.
    std::vector<float> hits;
  };
  /// A voxel the scan's coloured points fall in: their channel sums and count (whole numbers,
  /// so the mean comes out exactly as the insertion computes it).
  struct ColourSum {
    std::int32_t x, y, z;
    std::uint32_t r, g, b, points;
  };

  std::vector<Block> blocks;  ///< sorted by key; also the blocks of `colours`' voxels
  std::vector<ColourSum> colours;
  std::size_t free_updates = 0, occupied_updates = 0;

  std::size_t bytes() const {
    std::size_t n = sizeof(*this) + blocks.capacity() * sizeof(Block) + colours.capacity() * sizeof(ColourSum);
    for (const Block& b : blocks) n += b.hits.capacity() * sizeof(float);
    return n;
  }
};

}  // namespace rangemap
