#include <rangemap/maps/CastScan.h>
#include <rangemap/maps/VoxelMap.h>

#include "CastScanRays.h"
#include "PackedVoxelIndex.h"
#include "RayTracing.h"
#include "ScanRays.h"
#include "VoxelUpdateSet.h"

#include <stdexcept>

// VoxelMap's ray-cast insertion in its two halves: castScan (the scan's rays into free and
// occupied bits, reading none of the map's voxels) and insertScan(scan, cast) (the update rule
// applied to them, VoxelMap.cpp).

namespace rangemap {

CastScan::CastScan() : rays_(std::make_unique<Rays>()) {}
CastScan::~CastScan() = default;
CastScan::CastScan(CastScan&&) noexcept = default;
CastScan& CastScan::operator=(CastScan&&) noexcept = default;

const InsertStats& CastScan::stats() const {
  static const InsertStats none;
  return rays_ ? rays_->stats : none;
}

bool VoxelMap::insertScan(const Scan& scan, InsertStats* stats) {
  return insertScan(scan, castScan(scan, end_buffer_), stats);
}

CastScan VoxelMap::castScan(const Scan& scan) const {
  std::vector<std::uint64_t> end_buffer;
  return castScan(scan, end_buffer);
}

CastScan VoxelMap::castScan(const Scan& scan, std::vector<std::uint64_t>& end_buffer) const {
  CastScan cast;
  CastScan::Rays& out = *cast.rays_;
  out.occupancy = options_.occupancy;
  out.discretize = options_.discretize;
  out.stats.points = scan.size();
  const OccupancyOptions& o = options_.occupancy;
  detail::TraceContext c{
      scan.origin.cast<double>(), VoxelIndex::Zero(), o.resolution, inv_resolution_, o.sigma_extent, hit_, miss_};
  if (!voxelIndexOf(scan.origin, inv_resolution_, c.origin_index)) {
    out.stats.out_of_bounds = scan.size();
    return cast;
  }
  const bool uncertain = o.sensor_model == SensorModel::range_uncertainty && scan.hasSigmas();
  // Rays found where the scan was built are taken as they are (one per distinct end voxel).
  const std::optional<EndVoxelGrid> grid = endVoxelGrid();
  const bool found = grid && !uncertain && scan.end_voxels.foundFor(scan, *grid);
  std::vector<detail::RayEnd> own;
  if (found) {
    out.stats.out_of_bounds += scan.end_voxels.outOfBounds();
    out.stats.clipped += scan.end_voxels.clipped();
  } else {
    own = detail::scanRays(scan, c.origin, o, inv_resolution_, {options_.discretize, uncertain, options_.threads},
                           end_buffer, out.stats);
  }
  const std::vector<detail::RayEnd>& rays = found ? scan.end_voxels.rays() : own;
  const KeyBox box = found ? detail::rayBox(scan.end_voxels.rayVoxels(), c.origin_index)
                           : detail::rayBox(rays, c.origin_index, c.extent, inv_resolution_);
  out.updates.emplace(box.lo, box.hi);
  out.bands = detail::traceRays(c, rays, options_.threads, *out.updates);
  return cast;
}

bool VoxelMap::insertScan(const Scan& scan, CastScan cast, InsertStats* stats_out) {
  // A cast holds voxel keys and updates made with the caster's resolution, sensor model and
  // max range; any map with the same options would have cast the same (the scan is in map
  // coordinates), so a moved map or a snapshot applies it too.
  if (!cast.rays_) throw std::invalid_argument("VoxelMap::insertScan: the cast was moved from");
  if (cast.rays_->occupancy != options_.occupancy || cast.rays_->discretize != options_.discretize) {
    throw std::invalid_argument(
        "VoxelMap::insertScan: the scan was cast by a map with other options (occupancy or discretize)");
  }
  CastScan::Rays& in = *cast.rays_;
  InsertStats stats = in.stats;
  if (!in.updates) {  // the origin lies outside the map's keys
    if (stats_out) *stats_out += stats;
    return false;
  }
  const detail::VoxelUpdateSet& updates = *in.updates;
  // Band voxels take their mean update, other occupied ones a plain hit.
  const auto hit_update = [&](const VoxelIndex& v) {
    if (in.bands.empty()) return hit_;
    const auto it = in.bands.find(detail::packVoxelIndex(v));
    return it == in.bands.end() ? hit_ : static_cast<float>(it->second.sum / it->second.count);
  };
  if (recording_) {
    recordUpdates(updates, hit_update, in.bands.empty(), scan, *recording_);
  } else {
    applyUpdates(updates, hit_update);
    if (options_.colour && scan.hasColours()) fuseColours(scan);
  }
  stats.free_updates = updates.freeCount();
  stats.occupied_updates = updates.occupiedCount();
  if (stats_out) *stats_out += stats;
  return stats.free_updates + stats.occupied_updates > 0;
}

}  // namespace rangemap
