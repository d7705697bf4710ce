#pragma once

#include <rangemap/core/KeyBox.h>
#include <rangemap/maps/RayEnd.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace rangemap {

struct Scan;

/// The grid on which a map casts one ray per distinct end voxel (a VoxelMap with discretize on
/// and the point sensor model): what it asks a scan's builder to find the ends on.
struct EndVoxelGrid {
  double resolution = 0;    ///< metres
  double max_range_m = -1;  ///< rays longer than this are cut here (negative: never)
  bool operator==(const EndVoxelGrid&) const = default;
};

/// A scan's distinct ray ends on one grid, found by whoever builds the scan instead of by the
/// map that inserts it. Batch insertion finds them on the threads that project depth images, a
/// band of points at a time while the points are still in cache, while the map inserts earlier
/// scans. A map uses them only when they were found for the scan it is given (same origin,
/// number of points and of free ends, and grid); code that changes a scan's points after they
/// were found must clear them (Scan::clear does).
class ScanEndVoxels {
 public:
  /// Begins finding the ends of rays from `origin` on `grid`, forgetting earlier ones. With the
  /// number of points to come, room for their keys is made once, not grown band by band.
  void start(const EndVoxelGrid& grid, const Eigen::Vector3f& origin, std::size_t points = 0);
  /// The scan's next `n` points, in order from its first.
  void add(const Eigen::Vector3f* points, std::size_t n);
  /// Once every point of the scan was added and its free ends are in place.
  void finish(const Scan& scan);

  bool started() const { return started_; }
  /// Whether they are the ends of this scan on this grid (finished, and found for it).
  bool foundFor(const Scan& scan, const EndVoxelGrid& grid) const;
  void clear();

  /// One ray per distinct end voxel, to its centre: the hits first (hitCount of them), then the
  /// rays cut at max range and the free rays, each part in a fixed order (whatever the thread
  /// count); and the box of their voxels.
  const std::vector<RayEnd>& rays() const { return rays_; }
  std::size_t hitCount() const { return hits_; }
  const KeyBox& rayVoxels() const { return ray_box_; }
  /// Points and free ends outside the addressable range, and rays cut at max range.
  std::size_t outOfBounds() const { return out_of_bounds_; }
  std::size_t clipped() const { return clipped_; }

 private:
  EndVoxelGrid grid_;
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  double inv_resolution_ = 0;
  bool started_ = false, found_ = false;
  std::size_t points_ = 0, free_ends_ = 0;
  // While finding: the added points' end keys without repeats in a row, ends_[0, kept_), their
  // box and counts. Kept between scans, as the scan's points are.
  std::vector<std::uint64_t> ends_;
  std::size_t kept_ = 0, valid_ = 0;
  KeyBox box_;
  std::vector<std::uint64_t> keys_;  // the distinct ends' keys, kept for their memory
  std::vector<RayEnd> rays_;
  KeyBox ray_box_;
  std::size_t hits_ = 0, out_of_bounds_ = 0, clipped_ = 0;
};

}  // namespace rangemap
