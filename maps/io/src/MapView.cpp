#include <rangemap/maps/io/HtmlView.h>

#include <cmath>

namespace rangemap::io {
namespace {

/// Each leaf of an OctoMap tree as a cell (a pruned leaf keeps its level), sorted by occupancy.
template <class Tree, class Colour>
void addLeaves(const Tree& tree, MapView& view, Colour&& colour_of) {
  const double res = tree.getResolution();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const double half = it.getSize() / 2;
    const ViewCell cell{VoxelIndex(int(std::lround((it.getX() - half) / res)), int(std::lround((it.getY() - half) / res)),
                                   int(std::lround((it.getZ() - half) / res))),
                        int(tree.getTreeDepth() - it.getDepth())};
    if (tree.isNodeOccupied(*it)) {
      view.occupied.push_back(cell);
      colour_of(*it, view);
    } else {
      view.free.push_back(cell);
    }
  }
}

template <class Octree>
MapView octreeView(const Octree& map) {
  MapView view;
  view.resolution = map.resolution();
  view.origin = map.mapOrigin();
  return view;
}

}  // namespace

MapView mapViewOf(const VoxelMap& map) {
  MapView view;
  view.resolution = map.resolution();
  view.origin = map.mapOrigin();
  const bool colour = map.scanFields().colours;
  map.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) {
    if (!map.isOccupied(v)) {
      view.free.push_back({i, 0});
      return;
    }
    view.occupied.push_back({i, 0});
    if (colour) view.colours.push_back(map.colourOf(i).value_or(RGB8{255, 255, 255}));
  });
  return view;
}

MapView mapViewOf(const OccupancyOctree& map) {
  MapView view = octreeView(map);
  addLeaves(map.octree(), view, [](const auto&, MapView&) {});
  return view;
}

MapView mapViewOf(const ColourOctree& map) {
  MapView view = octreeView(map);
  addLeaves(map.octree(), view, [](const octomap::ColorOcTreeNode& node, MapView& v) {
    const auto c = node.getColor();
    v.colours.push_back({c.r, c.g, c.b});
  });
  return view;
}

}  // namespace rangemap::io
