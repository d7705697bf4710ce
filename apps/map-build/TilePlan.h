#pragma once

#include "Config.h"

#include <rangemap/core/Pose3D.h>
#include <rangemap/maps/OctreeTile.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace rangemap::app {

/// A frame of the input that a tiled build inserts, with the robot pose the plan gave it and the
/// tiles its rays may reach (conservatively: an extra tile costs time, never correctness).
struct PlannedFrame {
  std::size_t index = 0;  ///< in the input
  Pose3D robot_pose;
  std::vector<std::uint32_t> tiles;  ///< into TilePlan::tiles
};

struct PlannedTile {
  OctreeTile tile;
  double cost = 0;  ///< estimated work: voxels its rays cross and end points in it
  int group = 0;    ///< the tile job that builds it
};

/// What `map-build plan` decides and the tile jobs and the merge follow: the map's options, the
/// frames in input order, the tiles in the tree's depth-first order, and their groups.
struct TilePlan {
  MapBuildConfig config;  ///< paths absolute
  int tile_depth = 0;
  int groups = 1;
  std::vector<PlannedFrame> frames;
  std::vector<PlannedTile> tiles;
  nlohmann::json plan_summary;  ///< frames read, used and skipped; points; seconds

  std::vector<OctreeTile> tilesOf(int group) const;

  nlohmann::json toJson() const;
  /// Throws std::invalid_argument for a plan that is not one (naming what is wrong).
  static TilePlan fromJson(const nlohmann::json& j);
};

/// The files of a plan folder.
namespace plan_files {
std::string plan(const std::string& dir);
std::string request(const std::string& dir);
std::string fragment(const std::string& dir, std::size_t output, const OctreeTile& tile);
std::string logs(const std::string& dir);
}  // namespace plan_files

/// Reads PLAN_DIR/plan.json; throws FileError naming it when missing or damaged.
TilePlan loadPlan(const std::string& dir);
/// Writes PLAN_DIR/plan.json atomically.
void savePlan(const TilePlan& plan, const std::string& dir);

}  // namespace rangemap::app
