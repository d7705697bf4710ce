#include <rangemap/maps/ColourOctree.h>
#include <rangemap/maps/OccupancyOctree.h>

#include "OctoMapUpdate.h"
#include "OctreeBatchUpdate.h"
#include "OctreeQueries.h"
#include "OctreeUncertainInsertion.h"

#include <cmath>
#include <stdexcept>
#include <unordered_map>

namespace rangemap {

ColourOctree::ColourOctree(const OctreeOptions& options, const Eigen::Vector3d& map_origin)
    : options_(options), map_origin_(map_origin), tree_(options.occupancy.resolution) {
  applyOccupancyOptions(options_.occupancy, tree_);
}

bool ColourOctree::insertScan(const Scan& scan, InsertStats* stats) {
  const InsertStats inserted =
      options_.occupancy.sensor_model == SensorModel::range_uncertainty
          ? detail::insertUncertainScan(tree_, scan, options_, known_keys_)
          : detail::insertOctoMapScan(tree_, scan, options_.occupancy.max_range_m, options_.discretize, options_.threads, known_keys_);

  // Mean colour per end voxel of this scan, then one integration per voxel.
  const OctoMapKeying keying(tree_.getResolution());
  std::unordered_map<octomap::OcTreeKey, Eigen::Vector4d, octomap::OcTreeKey::KeyHash> sums;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3f& p = scan.points[i];
    if (options_.occupancy.max_range_m >= 0 && (p - scan.origin).norm() > options_.occupancy.max_range_m) continue;
    octomap::OcTreeKey key;
    if (!keying.coordToKeyChecked(octomap::point3d(p.x(), p.y(), p.z()), key)) continue;
    const RGB8 c = scan.hasColours() ? scan.colours[i] : RGB8{255, 255, 255};
    auto it = sums.try_emplace(key, Eigen::Vector4d::Zero()).first;
    it->second += Eigen::Vector4d(c.r, c.g, c.b, 1.0);
  }
  for (const auto& [key, sum] : sums) {
    const Eigen::Vector3d mean = sum.head<3>() / sum.w();
    tree_.integrateNodeColor(key, std::uint8_t(std::lround(mean.x())), std::uint8_t(std::lround(mean.y())),
                             std::uint8_t(std::lround(mean.z())));
  }
  if (stats) *stats += inserted;
  return inserted.free_updates + inserted.occupied_updates > 0;
}

std::optional<double> ColourOctree::occupancyAt(const Eigen::Vector3d& p) const { return detail::occupancyIn(tree_, p); }

Occupancy ColourOctree::stateAt(const Eigen::Vector3d& p) const { return detail::stateIn(tree_, p); }

std::optional<Eigen::Vector3d> ColourOctree::castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                                    double max_range_m) const {
  return detail::castRayIn(tree_, origin, direction, max_range_m, known_keys_);
}

void ColourOctree::forEachOccupiedInBox(const Eigen::AlignedBox3d& box, const std::function<void(const OccupiedCell&)>& visit) const {
  detail::forEachOccupiedIn(tree_, box, visit);
}
std::optional<RGB8> ColourOctree::colourAt(const Eigen::Vector3d& p) const {
  const auto* node = detail::leafAt(tree_, p);
  if (!node || !node->isColorSet()) return std::nullopt;
  const auto c = node->getColor();
  return RGB8{c.r, c.g, c.b};
}

}  // namespace rangemap
