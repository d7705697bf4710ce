#pragma once

#include "Config.h"

#include <rangemap/integration/MetricMap.h>
#include <rangemap/maps/ColourOctree.h>
#include <rangemap/maps/DepthImageView.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/OctreeTile.h>
#include <rangemap/maps/PointCloudMap.h>
#include <rangemap/maps/VoxelCloud.h>
#include <rangemap/maps/VoxelMap.h>
#include <rangemap/maps/io/HtmlView.h>

#include <nlohmann/json.hpp>

#include <map>
#include <memory>
#include <optional>

namespace rangemap::app {

/// The maps the requested outputs need (and only those), fed together as one MetricMap.
class MapSet {
 public:
  /// Throws std::invalid_argument for option combinations that cannot work (a usage error).
  explicit MapSet(const MapBuildConfig& config);

  bool insertScan(const Scan& scan, InsertStats* stats);
  /// The voxel map's castScan, when it takes the scans as built (as endVoxelGrid); nothing
  /// otherwise. Thread-safe beside insertScan.
  std::optional<CastScan> castScan(const Scan& scan) const;
  /// insertScan with the voxel map's rays cast already (castScan of this scan).
  bool insertScan(const Scan& scan, std::optional<CastScan> cast, InsertStats* stats);
  /// With --insertion projective, depth images go whole to the voxel map (the only map then).
  bool wantsDepthImages() const;
  bool insertDepthImage(const DepthImageView& image, InsertStats* stats);
  ScanFields scanFields() const { return fields_; }
  /// The voxel map's, when the scans it gets are those built (no --bbox crop, no tiles).
  std::optional<EndVoxelGrid> endVoxelGrid() const {
    if (!voxels_ || config_.bbox.size() == 6 || tiles_) return std::nullopt;
    return voxels_->endVoxelGrid();
  }
  Eigen::Vector3d mapOrigin() const { return Eigen::Vector3d::Zero(); }

  /// Writes every output to `temporary(output)`; the caller renames them into place.
  void writeOutputs(const std::function<std::string(const std::string&)>& temporary) const;

  /// A tile job's maps: of each scan only the rays that may reach these tiles are traced (every
  /// per-ray decision is the one the whole scan makes), and only updates inside the tiles are
  /// applied.
  void restrictToTiles(OctreeTileSet tiles) { tiles_.emplace(std::move(tiles)); }
  /// Writes the fragment of each output for each tile of the restriction, to path(output index,
  /// tile) (atomically): the subtree for .bt/.ot, the occupied voxel centres for .pcd/.ply/.png.
  void writeFragments(const std::function<std::string(std::size_t, const OctreeTile&)>& path) const;

  /// Per-map statistics: updates, leaves or voxels, memory.
  nlohmann::json summary() const;
  /// End points dropped because they fell outside --bbox.
  std::size_t outsideBox() const { return outside_box_; }

 private:
  const Scan& cropped(const Scan& scan);
  /// The tile job's insertion: trace the scan, keep the tiles' updates, apply them.
  bool insertInTiles(const Scan& scan, InsertStats& stats);
  /// The occupied voxel centres of the map behind .pcd/.ply/.png, by tile of the restriction.
  std::map<OctreeTile, std::vector<Eigen::Vector3f>> occupiedCentresByTile() const;
  /// The point-cloud map down-sampled to --resolution (what --map points writes).
  MapCloud downsampledPoints() const;
  /// The map behind .pcd/.ply/.png/.html as a 3D view, with the trajectory and statistics.
  io::MapView view() const;
  /// Throws std::invalid_argument unless the voxel map is the only map and nothing needs points.
  void checkProjective() const;
  /// --continue: the octree becomes the map read from `path`, and the voxel map its voxels
  /// (FileError for a damaged file, std::invalid_argument for a map the options cannot continue).
  void continueFrom(const std::string& path, const OctreeOptions& options);
  void continueVoxelMapFrom(const std::string& path);
  void checkContinuedResolution(const std::string& path, double resolution) const;

  MapBuildConfig config_;
  ScanFields fields_;
  std::unique_ptr<VoxelMap> voxels_;
  std::unique_ptr<OccupancyOctree> octree_;
  std::unique_ptr<ColourOctree> colour_octree_;
  std::unique_ptr<PointCloudMap> points_;
  InsertStats voxel_stats_, octree_stats_, colour_stats_, point_stats_;
  Scan crop_;
  std::vector<Eigen::Vector3d> trajectory_;  // each inserted frame's sensor origin (map frame = world)
  std::size_t outside_box_ = 0;
  std::optional<OctreeTileSet> tiles_;
};

}  // namespace rangemap::app
