#pragma once

#include <rangemap/maps/OccupancyOptions.h>

#include <concepts>
#include <functional>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rangemap {

/// One occupied voxel (or pruned octree leaf) found by a box query, in the map frame.
struct OccupiedCell {
  Eigen::Vector3d centre_m;
  double edge_m = 0;       ///< the edge of the voxel or leaf (a multiple of the resolution)
  double probability = 0;  ///< its occupancy probability
};

/// What every occupancy map answers, with one meaning for all of them (OccupancyOctree,
/// ColourOctree, VoxelMap). Coordinates are in the map frame (metres; mapOrigin() is where that
/// frame sits in the world).
/// - occupancyAt(p): the occupancy probability of the voxel holding p; nothing if unknown.
/// - stateAt(p): unknown, free or occupied (probability ≥ occupancy_threshold).
/// - castRay(origin, direction, max_range_m): the centre of the first occupied voxel the ray
///   enters, starting with the origin's own voxel, among voxels whose centre lies within
///   max_range_m of the origin; max_range_m ≤ 0: anywhere along the ray. Unknown voxels are
///   passed through. Nothing when no occupied voxel is found (or the origin is outside the
///   map's key range, or the direction is zero).
/// - forEachOccupiedInBox(box, visit): every occupied voxel or leaf that overlaps the box
///   (corners included), in no set order; only the parts of the map that overlap the box are
///   visited.
/// Thread-safety: these const queries may run concurrently with each other, never with an
/// insertion into the same map.
template <class M>
concept OccupancyMap = requires(const M& map, const Eigen::Vector3d& p, const Eigen::AlignedBox3d& box,
                                const std::function<void(const OccupiedCell&)>& visit) {
  { map.occupancyAt(p) } -> std::same_as<std::optional<double>>;
  { map.stateAt(p) } -> std::same_as<Occupancy>;
  { map.castRay(p, p, 1.0) } -> std::same_as<std::optional<Eigen::Vector3d>>;
  map.forEachOccupiedInBox(box, visit);
  { map.resolution() } -> std::convertible_to<double>;
  { map.mapOrigin() } -> std::convertible_to<Eigen::Vector3d>;
  { map.occupancyOptions() } -> std::convertible_to<OccupancyOptions>;
};

}  // namespace rangemap
