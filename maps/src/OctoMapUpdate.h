#pragma once

#include "VoxelUpdateSet.h"

#include <rangemap/maps/InsertStats.h>
#include <rangemap/maps/OctoMapRays.h>
#include <rangemap/maps/Scan.h>

#include <optional>

namespace rangemap::detail {

/// The free and occupied voxels of one scan under OctoMap's insertPointCloud semantics
/// (computeUpdate / computeDiscreteUpdate), each once, occupied winning over free.
class OctoMapScanUpdate {
 public:
  OctoMapScanUpdate(const OctoMapKeying& keying, const Scan& scan, double max_range, bool discretize,
                    int threads);

  /// Calls visit(key, occupied): every free voxel first, then every occupied one (OctoMap's
  /// order), each in raster order.
  template <class Visit>
  void forEach(Visit&& visit) const {
    if (!voxels_) return;
    voxels_->forEachFree([&](const Eigen::Vector3i& v) { visit(toKey(v), false); });
    voxels_->forEachOccupied([&](const Eigen::Vector3i& v) { visit(toKey(v), true); });
  }

  const InsertStats& stats() const { return stats_; }

  static Eigen::Vector3i toIndex(const octomap::OcTreeKey& k) { return {k[0], k[1], k[2]}; }
  static octomap::OcTreeKey toKey(const Eigen::Vector3i& v) {
    return octomap::OcTreeKey(static_cast<octomap::key_type>(v.x()), static_cast<octomap::key_type>(v.y()),
                              static_cast<octomap::key_type>(v.z()));
  }

 private:
  std::optional<RasterVoxelUpdateSet> voxels_;
  InsertStats stats_;
};

}  // namespace rangemap::detail
