#pragma once

#include "KeyVoxelSet.h"

#include <rangemap/maps/InsertStats.h>
#include <rangemap/maps/OctoMapRays.h>
#include <rangemap/maps/Scan.h>

#include <optional>
#include <vector>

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
    if (free_) free_->forEach([&](const octomap::OcTreeKey& k) { visit(k, false); });
    for (const auto& k : free_overflow_) visit(k, false);
    if (occupied_) occupied_->forEach([&](const octomap::OcTreeKey& k) { visit(k, true); });
    for (const auto& k : occupied_overflow_) visit(k, true);
  }

  const InsertStats& stats() const { return stats_; }

 private:
  std::optional<KeyVoxelSet> free_, occupied_;
  // Keys outside the bit box (only when the box would be too large for bits): sorted, unique.
  std::vector<octomap::OcTreeKey> free_overflow_, occupied_overflow_;
  InsertStats stats_;
};

}  // namespace rangemap::detail
