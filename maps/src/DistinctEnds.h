#pragma once

#include "ScanRays.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rangemap::detail {

// A point's end voxel, packed (packVoxelIndex), with this bit set when its ray is cut at max range.
constexpr std::uint64_t kCutBit = std::uint64_t{1} << 63;

/// A run of end voxels in an array of them, each unlike the one before it.
struct EndRun {
  std::size_t begin, count;
};

/// The end voxels' box, their runs, and what was counted on the way.
struct EndBox {
  KeyBox box;
  std::size_t valid = 0, clipped = 0;
  std::vector<EndRun> runs;
  void add(const EndBox& other);
};

/// Moves a ray cut at max range back to the cut (out of line, so that rayEndOf's common path
/// inlines into the per-point loops).
void cutAtMaxRange(const Eigen::Vector3d& origin, double max_range, double range_squared, double inv_resolution, RayEnd& out);

/// Where the ray to one point ends: the point itself, or cut at max range (then not a hit).
/// False for a point outside the addressable range.
inline bool rayEndOf(const Eigen::Vector3f& point, const Eigen::Vector3d& origin, double max_range_m,
                     double inv_resolution, RayEnd& out) {
  if (!voxelIndexOf(point, inv_resolution, out.index)) return false;
  out.end = point.cast<double>();
  out.hit = true;
  out.sigma = 0.0f;
  if (max_range_m < 0) return true;
  const double range_squared = (out.end - origin).squaredNorm();
  if (range_squared > max_range_m * max_range_m) cutAtMaxRange(origin, max_range_m, range_squared, inv_resolution, out);
  return true;
}

/// The end voxels of points[0, count), packed into ends[at, ...) (kCutBit where the ray is cut
/// at max range; max_range_m < 0: none is) without repeats in a row and without points outside
/// the addressable range, as one run; their box and counts. ends[at, at + count) is written.
EndBox packEndRun(const Eigen::Vector3f* points, std::size_t count, const Eigen::Vector3d& origin, double max_range_m,
                  double inv_resolution, std::uint64_t* ends, std::size_t at);

/// The scan's free rays (Scan::free_ends): cut at max range like any ray and never a hit; ends
/// outside the addressable range are counted and dropped.
std::vector<RayEnd> freeRaysOf(const Scan& scan, const Eigen::Vector3d& origin, double max_range_m, double inv_resolution,
                               InsertStats& stats);

/// The distinct ends of the runs' voxels and of the free rays (cut, never hits): the hits first,
/// then the others, each in BlockBitSet order (blocks in raster order, then voxels), packed. Marked
/// on `threads` threads (1: plain writes). False, and nothing, when the box is empty or too
/// large for bits.
struct DistinctEndKeys {
  std::vector<std::uint64_t> keys;
  std::size_t hits = 0;
};
bool distinctEndKeys(const std::uint64_t* ends, const EndBox& box, const std::vector<RayEnd>& free, int threads,
                     DistinctEndKeys& out);

/// The rays of distinct end keys: to each voxel's centre, σ 0, into `rays` (emptied first).
void raysOfDistinctEnds(const std::vector<std::uint64_t>& keys, std::size_t hits, double resolution, std::vector<RayEnd>& rays);

}  // namespace rangemap::detail
