#pragma once

#include "ScanRays.h"
#include "VoxelUpdateSet.h"

#include <rangemap/core/VoxelIndex.h>

#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace rangemap::detail {

/// Sum and count of the per-ray log-odds updates of the uncertainty model's band voxels.
struct BandSum {
  double sum = 0;
  int count = 0;
};
using BandSums = std::unordered_map<std::uint64_t, BandSum>;

/// What the ray-casting pass needs to know of the map.
struct TraceContext {
  Eigen::Vector3d origin;
  VoxelIndex origin_index;
  double resolution, inv_resolution, extent;
  float hit, miss;
};

/// Casts every ray into `updates` on `threads` threads: free up to the end voxel, which is
/// occupied for a hit and free for a ray cut at max range; rays with σ > 0 follow the
/// range-uncertainty model. Returns the band sums (empty for point hits). Calls updates.finish().
BandSums traceRays(const TraceContext& ctx, const std::vector<RayEnd>& rays, int threads, VoxelUpdateSet& updates);

}  // namespace rangemap::detail
