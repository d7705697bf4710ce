#pragma once

#include <rangemap/maps/ColourOctree.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/PointCloudMap.h>
#include <rangemap/maps/VoxelMap.h>

#include <type_traits>
#include <vector>

#include <Eigen/Core>

namespace rangemap {

/// A cloud in a map frame: float points (optionally coloured) and where the frame sits in the
/// world, in double precision. What the exporters write.
struct MapCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<RGB8> colours;  ///< empty, or one per point
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();

  /// Point i in world coordinates (map frame + origin), rounded to float once: what the
  /// exporters write.
  Eigen::Vector3f worldPoint(std::size_t i) const { return (points[i].cast<double>() + origin).cast<float>(); }
  /// Point i in world coordinates in double precision.
  Eigen::Vector3d worldPointInDouble(std::size_t i) const { return points[i].cast<double>() + origin; }
  /// worldPoint (float) or worldPointInDouble (double), for writers of either precision.
  template <class T>
  Eigen::Matrix<T, 3, 1> worldPointAs(std::size_t i) const {
    if constexpr (std::is_same_v<T, float>) {
      return worldPoint(i);
    } else {
      return worldPointInDouble(i);
    }
  }
  /// Whether a world coordinate lies beyond ±8192 m, where a float's step exceeds 1 mm (a map at
  /// UTM-scale coordinates): then the exporters write float64 coordinates.
  bool needsDoublePrecision() const;
};

/// A cloud of world points (from a file, say) as a MapCloud: origin zero when every finite point
/// lies within ±8192 m (float keeps millimetres there, and float coordinates come back exactly),
/// otherwise the first point beyond that, rounded to the metre, so that UTM-sized coordinates keep
/// their millimetres as float offsets. `colours` is empty or one per point.
MapCloud mapCloudOfWorldPoints(const std::vector<Eigen::Vector3d>& points, std::vector<RGB8> colours = {});

/// The centres of every occupied voxel at the finest resolution (pruned octree leaves are
/// expanded into their voxels), with colours where the map has them.
MapCloud occupiedVoxelCentres(const OccupancyOctree& map);
MapCloud occupiedVoxelCentres(const ColourOctree& map);
MapCloud occupiedVoxelCentres(const VoxelMap& map);
/// The points of a point-cloud map.
MapCloud asMapCloud(const PointCloudMap& map);

/// The default bound of toVoxelMap: 500 M voxels, 4 GB of voxels.
inline constexpr std::size_t kMaxVoxelsFromOctree = 500'000'000;

/// The same occupancy as an OctoMap tree: every known voxel of `map` becomes a leaf with its
/// log-odds (same resolution, options and origin); the tree is then pruned. Voxels outside
/// OctoMap's key range are skipped and counted in `skipped`.
OccupancyOctree toOccupancyOctree(const VoxelMap& map, std::size_t* skipped = nullptr);

/// The same occupancy as a voxel map, to continue mapping with VoxelMap from an OctoMap tree
/// (one read from .bt or .ot, say): every leaf becomes its voxels (a pruned leaf all of the
/// voxels it covers) with the leaf's log-odds, hit count 0 (OctoMap keeps none); a colour tree's
/// colours are kept when `options.colour`. The occupancy options (resolution included) and
/// origin are the tree's; the rest of `options` (discretize, colour, threads, insertion) is
/// taken as given. Throws std::length_error, before allocating, when the leaves would expand to
/// more than `max_voxels` voxels (a coarse pruned tree can stand for trillions).
VoxelMap toVoxelMap(const OccupancyOctree& tree, VoxelMapOptions options = {}, std::size_t max_voxels = kMaxVoxelsFromOctree);
VoxelMap toVoxelMap(const ColourOctree& tree, VoxelMapOptions options = {}, std::size_t max_voxels = kMaxVoxelsFromOctree);

}  // namespace rangemap
