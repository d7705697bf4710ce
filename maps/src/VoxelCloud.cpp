#include <rangemap/maps/VoxelCloud.h>

#include <rangemap/maps/OctoMapRays.h>

#include <algorithm>
#include <stdexcept>
#include <tuple>
#include <string>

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

/// The voxels a tree's leaves cover, refused beyond `max_voxels`.
template <class Tree>
std::size_t voxelCountOfLeaves(const Tree& tree, std::size_t max_voxels) {
  std::size_t total = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const int level = int(tree.getTreeDepth() - it.getDepth());
    const std::size_t voxels = std::size_t{1} << (3 * level);
    if (level > 20 || voxels > max_voxels - total) {
      throw std::length_error("toVoxelMap: the tree's leaves cover more than " + std::to_string(max_voxels) +
                              " voxels (a leaf at depth " + std::to_string(it.getDepth()) + " alone covers 2^" +
                              std::to_string(3 * level) + ")");
    }
    total += voxels;
  }
  return total;
}

/// Every leaf of the tree as its voxels in `out`; colour(leaf) gives the colour to keep, if any.
template <class Tree, class Colour>
void restoreLeaves(const Tree& tree, VoxelMap& out, Colour&& colour) {
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const int n = 1 << (tree.getTreeDepth() - it.getDepth());
    const octomap::OcTreeKey k = it.getIndexKey();  // the leaf's lowest key
    const VoxelIndex first = VoxelIndex(k[0], k[1], k[2]).array() - OctoMapKeying::kTreeMaxVal;
    const float log_odds = it->getLogOdds();
    const std::optional<RGB8> rgb = colour(*it);
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) out.restoreVoxel(first + VoxelIndex(x, y, z), log_odds, 0, rgb);
  }
}

template <class Map, class Colour>
VoxelMap voxelMapOfTree(const Map& map, VoxelMapOptions options, std::size_t max_voxels, Colour&& colour) {
  voxelCountOfLeaves(map.octree(), max_voxels);
  options.occupancy = map.occupancyOptions();
  VoxelMap out(options, map.mapOrigin());
  restoreLeaves(map.octree(), out, colour);
  return out;
}

}  // namespace

VoxelMap toVoxelMap(const OccupancyOctree& tree, VoxelMapOptions options, std::size_t max_voxels) {
  return voxelMapOfTree(tree, options, max_voxels, [](const auto&) { return std::optional<RGB8>(); });
}

VoxelMap toVoxelMap(const ColourOctree& tree, VoxelMapOptions options, std::size_t max_voxels) {
  const bool colour = options.colour;
  return voxelMapOfTree(tree, options, max_voxels, [&](const octomap::ColorOcTreeNode& node) -> std::optional<RGB8> {
    if (!colour) return std::nullopt;
    const octomap::ColorOcTreeNode::Color c = node.getColor();
    return RGB8{c.r, c.g, c.b};
  });
}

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
  // Blocks in index order (z, y, x), not the hash map's: the same map gives the same cloud
  // whatever order its blocks were made in (a map continued from a file, say).
  std::vector<std::pair<VoxelIndex, const VoxelMap::Block*>> blocks;
  map.forEachBlock([&](const VoxelIndex& first, const VoxelMap::Block& block) { blocks.emplace_back(first, &block); });
  std::sort(blocks.begin(), blocks.end(), [](const auto& a, const auto& b) {
    return std::tie(a.first.z(), a.first.y(), a.first.x()) < std::tie(b.first.z(), b.first.y(), b.first.x());
  });
  for (const auto& [first, block] : blocks) {
    for (int offset = 0; offset < VoxelMap::kBlockVoxels; ++offset) {
      if (!map.isOccupied(*block, offset)) continue;
      const VoxelIndex i = first + VoxelIndex(offset & 7, (offset >> 3) & 7, offset >> 6);
      out.points.push_back(map.centreOf(i).cast<float>());
      if (colour) out.colours.push_back(block->colours ? (*block->colours)[std::size_t(offset)] : RGB8{});
    }
  }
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
