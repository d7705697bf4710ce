#include <rangemap/maps/OccupancyOctree.h>

#include "OctoMapUpdate.h"
#include "OctreeBatchUpdate.h"
#include "OctreeQueries.h"

#include <stdexcept>

namespace rangemap {

OccupancyOctree::OccupancyOctree(const OccupancyOptions& options, const Eigen::Vector3d& map_origin)
    : options_(options), map_origin_(map_origin), tree_(options.resolution) {
  applyOccupancyOptions(options_, tree_);
}

bool OccupancyOctree::insertScan(const Scan& scan, InsertStats* stats) {
  const InsertStats inserted = detail::insertOctoMapScan(tree_, scan, options_.max_range, discretize_, threads_);
  if (stats) *stats += inserted;
  return inserted.free_updates + inserted.occupied_updates > 0;
}

std::optional<double> OccupancyOctree::occupancyAt(const Eigen::Vector3d& p) const { return detail::occupancyIn(tree_, p); }

Occupancy OccupancyOctree::stateAt(const Eigen::Vector3d& p) const { return detail::stateIn(tree_, p); }

std::optional<Eigen::Vector3d> OccupancyOctree::castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                                        double max_range) const {
  octomap::point3d end;
  const bool hit = tree_.castRay(octomap::point3d(float(origin.x()), float(origin.y()), float(origin.z())),
                                 octomap::point3d(float(direction.x()), float(direction.y()), float(direction.z())),
                                 end, /*ignoreUnknownCells=*/true, max_range);
  if (!hit) return std::nullopt;
  return Eigen::Vector3d(end.x(), end.y(), end.z());
}

void OccupancyOctree::forEachOccupiedInBox(
    const Eigen::Vector3d& min, const Eigen::Vector3d& max,
    const std::function<void(const Eigen::Vector3d&, double, double)>& visit) const {
  const octomap::point3d lo(float(min.x()), float(min.y()), float(min.z()));
  const octomap::point3d hi(float(max.x()), float(max.y()), float(max.z()));
  for (auto it = tree_.begin_leafs_bbx(lo, hi), end = tree_.end_leafs_bbx(); it != end; ++it) {
    if (!tree_.isNodeOccupied(*it)) continue;
    visit(Eigen::Vector3d(it.getX(), it.getY(), it.getZ()), it.getSize(), it->getOccupancy());
  }
}

}  // namespace rangemap
