#pragma once

#include "PackedVoxelIndex.h"
#include "VoxelMapLayout.h"

#include <rangemap/core/KeyBox.h>
#include <rangemap/maps/OctoMapRays.h>
#include <rangemap/maps/OctreeOptions.h>
#include <rangemap/maps/Scan.h>
#include <rangemap/maps/ScanUpdates.h>
#include <rangemap/maps/VoxelMap.h>

#include <optional>

namespace rangemap::detail {

/// The range-uncertainty sensor model on an OctoMap tree. VoxelMap traces the scan, so the
/// model's free space and hit bands are exactly the voxel map's (the two grids share OctoMap's
/// key lattice), and each recorded voxel update is applied to the tree's leaf by OctoMap's own
/// clamped log-odds addition (updateNode). OctoMap has no such model; the octrees' point-hit
/// insertion is unchanged.
template <class Tree>
InsertStats insertUncertainScan(Tree& tree, const Scan& scan, const OctreeOptions& options, std::optional<KeyBox>& known_keys) {
  VoxelMapOptions tracing;
  tracing.occupancy = options.occupancy;
  tracing.discretize = options.discretize;
  tracing.threads = options.threads;
  VoxelMap tracer(tracing);
  InsertStats stats;
  const ScanUpdates updates = tracer.traceScan(scan, &stats);
  const float miss = logOdds(options.occupancy.prob_miss), hit = logOdds(options.occupancy.prob_hit);
  const VoxelIndex to_key = VoxelIndex::Constant(32768);
  auto update = [&](const VoxelIndex& block, int i, float delta) {
    const VoxelIndex v = block * 8 + VoxelIndex(i & 7, (i >> 3) & 7, i >> 6) + to_key;
    if ((v.array() < 0).any() || (v.array() > 65535).any()) return;  // beyond OctoMap's keys
    tree.updateNode(keyOfVoxelIndex(v), delta, false);
    if (known_keys) known_keys->add(v);
  };
  for (const ScanUpdates::Block& b : updates.blocks) {
    const VoxelIndex block = unpackVoxelIndex(b.key);
    forEachBit(b.free.data(), [&](int i) { update(block, i, miss); });
    std::size_t k = 0;
    forEachBit(b.occupied.data(), [&](int i) { update(block, i, b.hits.empty() ? hit : b.hits[k++]); });
  }
  return stats;
}

}  // namespace rangemap::detail
