#pragma once

#include <rangemap/core/KeyBox.h>
#include <rangemap/maps/OccupancyMap.h>
#include <rangemap/maps/OctoMapRays.h>
#include <rangemap/maps/OccupancyOptions.h>

#include <octomap/octomap_types.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <functional>
#include <optional>

// The OccupancyMap queries over an OctoMap tree of any node type (OcTree, ColorOcTree).

namespace rangemap::detail {

inline octomap::point3d toPoint3d(const Eigen::Vector3d& p) { return {float(p.x()), float(p.y()), float(p.z())}; }

/// The leaf holding p, or null; as OctoMap's search(x, y, z) but without its error message on
/// standard error for a point outside the keys (or NaN), one line per query of a large batch.
template <class Tree>
const typename Tree::NodeType* leafAt(const Tree& tree, const Eigen::Vector3d& p) {
  octomap::OcTreeKey key;
  if (!tree.coordToKeyChecked(p.x(), p.y(), p.z(), key)) return nullptr;
  return tree.search(key);
}

/// The occupancy probability of the leaf holding p; nothing when p is unknown.
template <class Tree>
std::optional<double> occupancyIn(const Tree& tree, const Eigen::Vector3d& p) {
  const auto* node = leafAt(tree, p);
  if (!node) return std::nullopt;
  return node->getOccupancy();
}

/// Unknown, free or occupied (by the tree's own threshold) at p.
template <class Tree>
Occupancy stateIn(const Tree& tree, const Eigen::Vector3d& p) {
  const auto* node = leafAt(tree, p);
  if (!node) return Occupancy::unknown;
  return tree.isNodeOccupied(node) ? Occupancy::occupied : Occupancy::free;
}

/// A metric box holding every leaf of the tree: that of `known_keys` when the map kept one,
/// else the tree's own extent (const getMetricMin/Max walk every leaf).
template <class Tree>
Eigen::AlignedBox3d knownMetricBox(const Tree& tree, const std::optional<KeyBox>& known_keys) {
  if (known_keys) {
    const double res = tree.getResolution();
    const Eigen::Vector3d lo = (known_keys->lo.array() - OctoMapKeying::kTreeMaxVal).cast<double>() * res;
    const Eigen::Vector3d hi = (known_keys->hi.array() - OctoMapKeying::kTreeMaxVal + 1).cast<double>() * res;
    return {lo, hi};
  }
  double lo[3], hi[3];
  tree.getMetricMin(lo[0], lo[1], lo[2]);
  tree.getMetricMax(hi[0], hi[1], hi[2]);
  return {Eigen::Vector3d(lo[0], lo[1], lo[2]), Eigen::Vector3d(hi[0], hi[1], hi[2])};
}

/// OctoMap's castRay, passing unknown voxels. Without a max range the walk is bounded by the
/// map's known box (no occupied leaf lies beyond it), where OctoMap's own would walk to the
/// edge of its key range and warn there.
template <class Tree>
std::optional<Eigen::Vector3d> castRayIn(const Tree& tree, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                         double max_range_m, const std::optional<KeyBox>& known_keys) {
  // OctoMap's castRay gives false for an origin outside the keys (or NaN) too, but says so on
  // standard error, once per ray of a batch.
  octomap::OcTreeKey origin_key;
  if (tree.size() == 0 || !(direction.squaredNorm() > 0) || !tree.coordToKeyChecked(toPoint3d(origin), origin_key)) return std::nullopt;
  const Eigen::AlignedBox3d known = knownMetricBox(tree, known_keys);
  const Eigen::Vector3d box_lo = known.min(), box_hi = known.max();
  const double reach = (origin.cwiseMax(box_hi) - origin.cwiseMin(box_lo)).norm() + tree.getResolution();
  octomap::point3d end;
  const double range = max_range_m > 0 ? std::min(max_range_m, reach) : reach;
  if (!tree.castRay(toPoint3d(origin), toPoint3d(direction), end, /*ignoreUnknownCells=*/true, range)) return std::nullopt;
  return Eigen::Vector3d(end.x(), end.y(), end.z());
}

/// Every occupied leaf overlapping the box, through OctoMap's bounding-box leaf iterator, which
/// descends only into subtrees that overlap it.
template <class Tree>
void forEachOccupiedIn(const Tree& tree, const Eigen::AlignedBox3d& box, const std::function<void(const OccupiedCell&)>& visit) {
  if (box.isEmpty() || tree.size() == 0) return;
  for (auto it = tree.begin_leafs_bbx(toPoint3d(box.min()), toPoint3d(box.max())), end = tree.end_leafs_bbx(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    visit({Eigen::Vector3d(it.getX(), it.getY(), it.getZ()), it.getSize(), it->getOccupancy()});
  }
}

}  // namespace rangemap::detail
