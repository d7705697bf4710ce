#pragma once

#include <rangemap/maps/OccupancyOptions.h>

#include <Eigen/Core>

#include <optional>

namespace rangemap::detail {

/// The occupancy probability of the leaf holding p in an OctoMap tree (any node type); nothing
/// when p is unknown.
template <class Tree>
std::optional<double> occupancyIn(const Tree& tree, const Eigen::Vector3d& p) {
  const auto* node = tree.search(p.x(), p.y(), p.z());
  if (!node) return std::nullopt;
  return node->getOccupancy();
}

/// Unknown, free or occupied (by the tree's own threshold) at p.
template <class Tree>
Occupancy stateIn(const Tree& tree, const Eigen::Vector3d& p) {
  const auto* node = tree.search(p.x(), p.y(), p.z());
  if (!node) return Occupancy::unknown;
  return tree.isNodeOccupied(node) ? Occupancy::occupied : Occupancy::free;
}

}  // namespace rangemap::detail
