#pragma once

#include <rangemap/core/RGB8.h>
#include <rangemap/core/VoxelIndex.h>
#include <rangemap/maps/ColourOctree.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/VoxelMap.h>

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace rangemap::io {

/// A cube of the map: the voxel index of its lowest corner at the finest resolution and its
/// level (edge = resolution·2^level; pruned octree leaves have levels above 0).
struct ViewCell {
  VoxelIndex first = VoxelIndex::Zero();
  int level = 0;
};

/// What the 3D view shows: occupied and free cells in the map frame, the sensor's path in the
/// world, and the run's statistics as label–value rows.
struct MapView {
  double resolution = 0.1;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< where the map frame sits in the world
  std::vector<ViewCell> occupied;
  std::vector<RGB8> colours;  ///< empty, or one per occupied cell
  std::vector<ViewCell> free;
  std::vector<Eigen::Vector3d> trajectory;  ///< world positions of the frames, in order
  std::vector<std::pair<std::string, std::string>> statistics;
};

/// The occupied and free cells of a map (colours where it keeps them), its resolution and origin.
MapView mapViewOf(const VoxelMap& map);
MapView mapViewOf(const OccupancyOctree& map);
MapView mapViewOf(const ColourOctree& map);

struct HtmlViewOptions {
  /// Above this many occupied voxels the page shows a coarser level (cells merged by 2³ until
  /// under the budget) and says so; free cells are merged likewise.
  std::size_t voxel_budget = 2'000'000;
  /// Where three.js r111 lives (three.min.js, examples/js/controls/OrbitControls.js); empty:
  /// $RANGEMAP_THREE_JS, else Debian's libjs-three folder /usr/share/javascript/three.
  std::string three_js_dir;
  std::string title = "rangemap";
};

/// One self-contained HTML file that opens in a browser from disk, without network or server:
/// three.js and the view's script are embedded, with the map as data. Occupied cells are drawn
/// as instanced cubes coloured by height (or by their colour), the trajectory as a line with
/// the frame positions, axes and a 1 m grid; orbit, pan and zoom with the mouse; buttons and
/// keys (c, f, t) switch colour mode, a translucent free-space slice at a chosen height, and
/// the trajectory (also from the address: #free=<z>&colour=voxel&trajectory=0); a panel lists
/// the statistics. The page sets data-voxels (occupied voxels), data-slice-cells,
/// data-cells (cubes drawn), data-rendered (after the first frame) and data-errors on <body>
/// for tests. Atomic; FileError if three.js is missing or the file cannot be written.
void writeHtmlView(const MapView& view, const std::string& path, const HtmlViewOptions& options = {});

}  // namespace rangemap::io
