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

bool OccupancyOctree::insertScanRayByRay(const Scan& scan, InsertStats* stats) {
  if (options_.occupancy.max_range_m >= 0 || options_.discretize || options_.occupancy.sensor_model == SensorModel::range_uncertainty) {
    throw std::invalid_argument("ray-by-ray insertion is OctoMap's insertPointCloudRays: no maximum range, no discretize, point hits only");
  }
  if (!scan.free_ends.empty()) throw std::invalid_argument("ray-by-ray insertion has no rays without a return (free_ends)");
  InsertStats s;
  s.points = scan.points.size();
  const octomap::point3d origin(scan.origin.x(), scan.origin.y(), scan.origin.z());
  octomap::OcTreeKey key;
  octomap::KeyRay ray;
  octomap::Pointcloud cloud;
  cloud.reserve(scan.points.size());
  KeyBox box;
  auto add = [&box](const octomap::OcTreeKey& k) { box.add(VoxelIndex(int(k[0]), int(k[1]), int(k[2]))); };
  if (tree_.coordToKeyChecked(origin, key)) {
    add(key);
    for (const Eigen::Vector3f& p : scan.points) {
      const octomap::point3d end(p.x(), p.y(), p.z());
      if (!tree_.coordToKeyChecked(end, key)) continue;
      add(key);  // every key of the ray lies between its two ends, axis by axis
      cloud.push_back(end);
      tree_.computeRayKeys(origin, end, ray);  // for the stats only: OctoMap walks it again below
      s.free_updates += ray.size();
    }
  }
  s.out_of_bounds = scan.points.size() - cloud.size();
  s.occupied_updates = cloud.size();
  tree_.insertPointCloudRays(cloud, origin, -1, /*lazy_eval=*/false);
  if (known_keys_ && cloud.size() > 0) known_keys_->add(box);
  if (stats) *stats += s;
  return cloud.size() > 0;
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
