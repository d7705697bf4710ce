#include <rangemap/maps/OccupancyOctree.h>

#include "OctoMapUpdate.h"
#include "OctreeBatchUpdate.h"
#include "OctreeQueries.h"
#include "OctreeUncertainInsertion.h"

#include <stdexcept>

namespace rangemap {

OccupancyOctree::OccupancyOctree(const OctreeOptions& options, const Eigen::Vector3d& map_origin)
    : options_(options), map_origin_(map_origin), tree_(options.occupancy.resolution) {
  applyOccupancyOptions(options_.occupancy, tree_);
}

bool OccupancyOctree::insertScan(const Scan& scan, InsertStats* stats) {
  const InsertStats inserted =
      options_.occupancy.sensor_model == SensorModel::range_uncertainty
          ? detail::insertUncertainScan(tree_, scan, options_, known_keys_)
          : detail::insertOctoMapScan(tree_, scan, options_.occupancy.max_range_m, options_.discretize, options_.threads, known_keys_);
  if (stats) *stats += inserted;
  return inserted.free_updates + inserted.occupied_updates > 0;
}

// The known keys stay as they are: neither step makes a voxel known or unknown.
void OccupancyOctree::toMaxLikelihood() {
  tree_.toMaxLikelihood();
  tree_.prune();
}

std::optional<double> OccupancyOctree::occupancyAt(const Eigen::Vector3d& p) const { return detail::occupancyIn(tree_, p); }

Occupancy OccupancyOctree::stateAt(const Eigen::Vector3d& p) const { return detail::stateIn(tree_, p); }

std::optional<Eigen::Vector3d> OccupancyOctree::castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                                       double max_range_m) const {
  return detail::castRayIn(tree_, origin, direction, max_range_m, known_keys_);
}

void OccupancyOctree::forEachOccupiedInBox(const Eigen::AlignedBox3d& box, const std::function<void(const OccupiedCell&)>& visit) const {
  detail::forEachOccupiedIn(tree_, box, visit);
}
}  // namespace rangemap
