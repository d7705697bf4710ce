#pragma once

#include <rangemap/core/KeyBox.h>
#include <rangemap/core/VoxelIndex.h>
#include <rangemap/maps/InsertStats.h>
#include <rangemap/maps/OccupancyOptions.h>
#include <rangemap/maps/RayEnd.h>
#include <rangemap/maps/Scan.h>

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace rangemap::detail {

using rangemap::RayEnd;

/// How a VoxelMap turns a scan into rays.
struct ScanRayOptions {
  bool discretize = true;  ///< one ray per distinct (end voxel, hit) pair, to the voxel centre
  bool uncertain = false;  ///< the range-uncertainty model: σ from the scan, per point
  int threads = 0;
};

/// The rays of a scan from `origin` (the scan's origin in double precision): cut at max range
/// (then not a hit), points outside the addressable range counted as out of bounds and dropped,
/// cut rays counted as clipped. `ends` is scratch kept by the caller between scans.
std::vector<RayEnd> scanRays(const Scan& scan, const Eigen::Vector3d& origin, const OccupancyOptions& options,
                             double inv_resolution, const ScanRayOptions& how, std::vector<std::uint64_t>& ends,
                             InsertStats& stats);

/// The voxel box of the origin and all rays, widened by the uncertainty model's hit bands.
KeyBox rayBox(const std::vector<RayEnd>& rays, const VoxelIndex& origin_index, double extent, double inv_resolution);
/// The same for rays without σ whose end voxels span `ends`.
KeyBox rayBox(const KeyBox& ends, const VoxelIndex& origin_index);

}  // namespace rangemap::detail
