#pragma once

#include <rangemap/maps/InsertStats.h>
#include <rangemap/maps/Scan.h>

#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace rangemap {

/// How a fused point moves when a new point matches it.
enum class PointFusion {
  /// MRPT's rule: the kept point becomes the mean of itself and the new one (1:1 weights), so
  /// each new point pulls it halfway and the latest points weigh most (a, b, c → ((a+b)/2 + c)/2).
  pairwise_mean,
  /// The mean of every point fused into it so far (a, b, c → (a+b+c)/3), colours likewise.
  count_weighted_mean,
};

/// Insertion options of PointCloudMap, with MRPT's CSimplePointsMap defaults.
struct PointCloudMapOptions {
  /// Decimation: a point is kept only if it is farther than this from the last point kept
  /// (≤ 0 keeps every point). With fuseWithExisting, also the matching distance.
  float minDistBetweenLaserPoints = 0.02f;
  /// Merge each new point with its nearest existing point within minDistBetweenLaserPoints (in
  /// 3D; MRPT matches in 2D), by `fusion`; unmatched points are appended.
  bool fuseWithExisting = false;
  PointFusion fusion = PointFusion::pairwise_mean;
  /// Reject 3D scans outright (MRPT's planar-map switch).
  bool isPlanarMap = false;
  /// Keep a colour per point (from scans that have them; white otherwise).
  bool colour = false;
};

/// A point-cloud map with MRPT's CSimplePointsMap insertion semantics. Points are floats in the
/// map frame; mapOrigin() places that frame in the world in double precision.
///
/// Differences from MRPT, on purpose: fusion matches in 3D; scans arrive without invalid points
/// (the integration drops them), so MRPT's quirk of dropping the first valid point after a run
/// of invalid ones does not arise.
///
/// Thread-safety: const methods may run concurrently, never with an insertion.
class PointCloudMap {
 public:
  explicit PointCloudMap(const PointCloudMapOptions& options = {},
                         const Eigen::Vector3d& map_origin = Eigen::Vector3d::Zero());

  /// Appends (or fuses) the scan's points; returns whether the map changed.
  bool insertScan(const Scan& scan, InsertStats* stats = nullptr);

  /// Replaces the cloud by the centroid of the points in each cubic cell of edge `leaf` (the
  /// semantics of pcl::VoxelGrid), colours averaged; cells are in increasing (z, y, x) order.
  void voxelDownsample(double leaf);

  ScanFields scanFields() const { return {options_.colour, false}; }
  const PointCloudMapOptions& options() const { return options_; }
  const Eigen::Vector3d& mapOrigin() const { return map_origin_; }
  const std::vector<Eigen::Vector3f>& points() const { return points_; }
  /// Empty unless options().colour.
  const std::vector<RGB8>& colours() const { return colours_; }
  std::size_t size() const { return points_.size(); }
  void clear();

 private:
  void append(const Eigen::Vector3f& p, const RGB8& c);
  void fuse(const Eigen::Vector3f& p, const RGB8& c);
  std::uint64_t cellOf(const Eigen::Vector3f& p) const;

  PointCloudMapOptions options_;
  Eigen::Vector3d map_origin_;
  std::vector<Eigen::Vector3f> points_;
  std::vector<RGB8> colours_;
  std::vector<std::uint32_t> fused_counts_;  // count-weighted fusion only: points merged into each
  // Fusion only: point indices by cell of edge minDistBetweenLaserPoints.
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

}  // namespace rangemap
