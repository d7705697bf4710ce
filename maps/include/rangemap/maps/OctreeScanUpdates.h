#pragma once

#include <rangemap/core/KeyBox.h>

#include <array>
#include <cstdint>
#include <vector>

namespace rangemap {

/// What one OctoMap-exact insertion (OccupancyOctree::insertScan with the OctoMap sensor model)
/// does to the tree, recorded (OccupancyOctree::traceScan) so that it can be applied later, or
/// again into some blocks only, without tracing the scan again: exact re-mapping keeps one per
/// scan. A block is the tree's node of 8×8×8 leaves (depth 13 of 16); about 140 bytes each.
struct OctreeScanUpdates {
  /// One node's updates: leaf i (the Morton index of the leaf inside the node, OctoMap's child
  /// order) is updated as a miss when bit i of `free` is set, as a hit when bit i of `occupied`
  /// is (never both).
  struct Block {
    std::uint64_t key = 0;  ///< the node's Morton code: its first leaf's key, Morton-coded, >> 9
    std::array<std::uint64_t, 8> free{}, occupied{};
  };

  std::vector<Block> blocks;  ///< sorted by key: the tree's depth-first order
  KeyBox key_box;             ///< holds every key updated
  std::size_t free_updates = 0, occupied_updates = 0;

  std::size_t bytes() const { return sizeof(*this) + blocks.capacity() * sizeof(Block); }
};

}  // namespace rangemap
