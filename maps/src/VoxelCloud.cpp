#include <rangemap/maps/VoxelCloud.h>

#include <rangemap/maps/OctoMapRays.h>

namespace rangemap {
namespace {

/// Visits the finest-resolution voxel centres of every occupied leaf of an OctoMap tree.
template <class Tree, class Visit>
void forEachOccupiedVoxel(const Tree& tree, Visit&& visit) {
  const double res = tree.getResolution();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const int n = 1 << (tree.getTreeDepth() - it.getDepth());
    const double size = it.getSize();
    const Eigen::Vector3d corner(it.getX() - size / 2, it.getY() - size / 2, it.getZ() - size / 2);
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) visit(corner + res * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5), *it);
  }
}

}  // namespace

MapCloud occupiedVoxelCentres(const OccupancyOctree& map) {
  MapCloud out;
  out.origin = map.mapOrigin();
  forEachOccupiedVoxel(map.octree(), [&](const Eigen::Vector3d& c, const auto&) { out.points.push_back(c.cast<float>()); });
  return out;
}

MapCloud occupiedVoxelCentres(const ColourOctree& map) {
  MapCloud out;
  out.origin = map.mapOrigin();
  forEachOccupiedVoxel(map.octree(), [&](const Eigen::Vector3d& c, const octomap::ColorOcTreeNode& node) {
    out.points.push_back(c.cast<float>());
    const auto col = node.getColor();
    out.colours.push_back(RGB8{col.r, col.g, col.b});
  });
  return out;
}

MapCloud occupiedVoxelCentres(const VoxelMap& map) {
  MapCloud out;
  out.origin = map.mapOrigin();
  const bool colour = map.scanFields().colours;
  map.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) {
    if (!map.isOccupied(v)) return;
    out.points.push_back(map.centreOf(i).cast<float>());
    if (colour) out.colours.push_back(map.colourOf(i).value_or(RGB8{}));
  });
  return out;
}

bool MapCloud::needsDoublePrecision() const {
  constexpr double kFloatKeepsMillimetres = 8192.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if ((worldPointInDouble(i).cwiseAbs().array() > kFloatKeepsMillimetres).any()) return true;
  }
  return false;
}

MapCloud mapCloudOfWorldPoints(const std::vector<Eigen::Vector3d>& points, std::vector<RGB8> colours) {
  constexpr double kFloatKeepsMillimetres = 8192.0;
  MapCloud cloud;
  for (const Eigen::Vector3d& p : points) {
    if (p.allFinite() && (p.cwiseAbs().array() > kFloatKeepsMillimetres).any()) {
      cloud.origin = p.array().round();
      break;
    }
  }
  cloud.points.reserve(points.size());
  for (const Eigen::Vector3d& p : points) cloud.points.push_back((p - cloud.origin).cast<float>());
  cloud.colours = std::move(colours);
  return cloud;
}

MapCloud asMapCloud(const PointCloudMap& map) {
  return MapCloud{map.points(), map.colours(), map.mapOrigin()};
}

OccupancyOctree toOccupancyOctree(const VoxelMap& map, std::size_t* skipped) {
  OccupancyOctree out({map.occupancyOptions()}, map.mapOrigin());
  octomap::OcTree& tree = out.octree();
  std::size_t n_skipped = 0;
  map.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) {
    const Eigen::Vector3i k = i.array() + OctoMapKeying::kTreeMaxVal;
    if ((k.array() < 0).any() || (k.array() > 65535).any()) {
      ++n_skipped;
      return;
    }
    tree.setNodeValue(keyOfVoxelIndex(k), v.log_odds, /*lazy_eval=*/true);
  });
  tree.updateInnerOccupancy();
  tree.prune();
  if (skipped) *skipped = n_skipped;
  return out;
}

}  // namespace rangemap
