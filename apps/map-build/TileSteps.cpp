#include "TileSteps.h"

#include "CloudFragments.h"
#include "Input.h"
#include "Interrupt.h"
#include "MapSet.h"
#include "OutputCommit.h"
#include "Planner.h"
#include "PosedFrames.h"
#include "TilePlan.h"

#include <rangemap/files/FileError.h>
#include <rangemap/integration/BatchInsert.h>
#include <rangemap/maps/io/OctreeTiles.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

namespace rangemap::app {
namespace {

namespace fs = std::filesystem;

std::string absolute(const std::string& path) { return path.empty() ? path : fs::absolute(path).lexically_normal().string(); }

/// The options that decide the map, for comparing plans: poses and threads aside.
nlohmann::json mapDeciding(const MapBuildConfig& c) {
  nlohmann::json j = c.toJson();
  j.erase("poses");
  j.erase("threads");
  return j;
}

/// Each tile's frames and their poses (as held, to the bit): a tile must be built again when
/// this list changes.
std::map<OctreeTile, std::vector<std::pair<std::size_t, Eigen::Matrix<double, 3, 4>>>> framesByTile(const TilePlan& plan) {
  std::map<OctreeTile, std::vector<std::pair<std::size_t, Eigen::Matrix<double, 3, 4>>>> out;
  for (const PlannedFrame& f : plan.frames) {
    Eigen::Matrix<double, 3, 4> pose;
    pose << f.robot_pose.rotation(), f.robot_pose.translation();
    for (std::uint32_t t : f.tiles) out[plan.tiles[t].tile].emplace_back(f.index, pose);
  }
  return out;
}

/// Removes the fragments a new plan cannot reuse: all of them when the map's options, the tile
/// depth or the outputs changed; otherwise those of tiles whose frames or poses changed.
std::size_t dropStaleFragments(const std::string& dir, const TilePlan& next) {
  if (!fs::exists(plan_files::plan(dir))) return 0;
  std::optional<TilePlan> old;
  try {
    old = loadPlan(dir);
  } catch (const FileError&) {
  }
  const bool same_options = old && mapDeciding(old->config) == mapDeciding(next.config) && old->tile_depth == next.tile_depth;
  std::size_t dropped = 0;
  auto drop = [&](const OctreeTile& tile) {
    for (std::size_t k = 0; k < next.config.outputs.size() || (old && k < old->config.outputs.size()); ++k) {
      std::error_code ec;
      dropped += fs::remove(plan_files::fragment(dir, k, tile), ec) ? 1 : 0;
    }
  };
  if (!same_options) {
    std::error_code ec;
    fs::remove_all(fs::path(dir) / "fragments", ec);
    return ~std::size_t{0};
  }
  const auto before = framesByTile(*old), after = framesByTile(next);
  for (const auto& [tile, frames] : before) {
    const auto it = after.find(tile);
    if (it == after.end() || it->second != frames) drop(tile);
  }
  for (const auto& [tile, frames] : after) {
    if (!before.contains(tile)) drop(tile);
  }
  return dropped;
}

bool hasAllFragments(const std::string& dir, const TilePlan& plan, const OctreeTile& tile) {
  for (std::size_t k = 0; k < plan.config.outputs.size(); ++k) {
    if (!fs::exists(plan_files::fragment(dir, k, tile))) return false;
  }
  return true;
}

/// The plan's frames of these tiles, read from the input in order, with the plan's poses.
std::function<std::optional<PosedObservation>()> plannedFrames(FrameSource& source, const std::vector<const PlannedFrame*>& frames,
                                                               const std::string& input) {
  return [&source, &frames, &input, next = std::size_t{0}]() mutable -> std::optional<PosedObservation> {
    while (next < frames.size() && !interrupted()) {
      std::optional<Frame> frame = source.next();
      if (frame && frame->index < frames[next]->index) continue;
      if (!frame || frame->index != frames[next]->index) {
        throw FileError(input, "frame " + std::to_string(frames[next]->index) + " of the tile plan is not in the input (was it changed?)");
      }
      const PlannedFrame& f = *frames[next++];
      return PosedObservation{frame->observation, f.robot_pose, frame->load, frame->world_points, frameLabel(*frame, input)};
    }
    return std::nullopt;
  };
}

}  // namespace

MapBuildConfig withAbsolutePaths(MapBuildConfig c) {
  c.input = absolute(c.input);
  if (c.poses != "odometry") c.poses = absolute(c.poses);
  c.continue_from = absolute(c.continue_from);
  for (std::string& out : c.outputs) out = absolute(out);
  return c;
}

int runPlan(MapBuildConfig config, const std::string& plan_dir) {
  config = withAbsolutePaths(std::move(config));
  const TilePlan plan = planTiles(config);
  const std::size_t dropped = dropStaleFragments(plan_dir, plan);
  savePlan(plan, plan_dir);
  if (!config.quiet) {
    std::size_t reusable = 0;
    for (const PlannedTile& t : plan.tiles) reusable += hasAllFragments(plan_dir, plan, t.tile) ? 1 : 0;
    std::fprintf(stderr, "map-build plan: %zu frames, %zu tiles at depth %d in %d groups -> %s", plan.frames.size(), plan.tiles.size(),
                 plan.tile_depth, plan.groups, plan_files::plan(plan_dir).c_str());
    if (reusable > 0) std::fprintf(stderr, " (%zu tiles already built%s)", reusable, dropped > 0 ? ", others dropped" : "");
    std::fprintf(stderr, "\n");
  }
  return 0;
}

int runPlanRequest(const std::string& plan_dir, bool quiet) {
  const std::string path = plan_files::request(plan_dir);
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open the tiled build's request");
  MapBuildConfig config;
  try {
    nlohmann::json j;
    in >> j;
    config = MapBuildConfig::fromJson(j.at("config"));
    config.tiling.tile_depth = j.at("tile_depth").get<int>();
    config.tiling.groups = j.at("groups").get<int>();
  } catch (const std::exception& e) {
    throw FileError(path, std::string("not a usable request: ") + e.what());
  }
  config.quiet = quiet;
  return runPlan(config, plan_dir);
}

int runTile(const std::string& plan_dir, int group, std::optional<int> threads, bool quiet) {
  const TilePlan plan = loadPlan(plan_dir);
  if (group < 0 || group >= plan.groups) {
    std::fprintf(stderr, "map-build tile: usage error: group %d is not in 0..%d\n", group, plan.groups - 1);
    return 2;
  }
  std::vector<OctreeTile> tiles;
  for (const OctreeTile& t : plan.tilesOf(group)) {
    if (!hasAllFragments(plan_dir, plan, t)) tiles.push_back(t);
  }
  if (tiles.empty()) {
    if (!quiet) std::fprintf(stderr, "map-build tile: group %d: every tile is built\n", group);
    return 0;
  }
  MapBuildConfig config = plan.config;
  if (threads) config.threads = *threads;
  config.quiet = quiet;
  const std::set<OctreeTile> wanted(tiles.begin(), tiles.end());
  std::vector<const PlannedFrame*> frames;
  for (const PlannedFrame& f : plan.frames) {
    if (std::any_of(f.tiles.begin(), f.tiles.end(), [&](std::uint32_t t) { return wanted.contains(plan.tiles[t].tile); })) {
      frames.push_back(&f);
    }
  }
  const OctreeTileSet set(tiles);
  MapSet maps(config);
  maps.restrictToTiles(set);
  catchInterrupts();
  std::unique_ptr<FrameSource> source = openInput(config);
  insertObservations(maps, plannedFrames(*source, frames, config.input), batchOptions(config));
  if (interrupted()) {
    std::fprintf(stderr, "map-build tile: interrupted; group %d wrote no fragment\n", group);
    return 1;
  }
  fs::create_directories(fs::path(plan_dir) / "fragments");
  maps.writeFragments([&](std::size_t k, const OctreeTile& t) { return plan_files::fragment(plan_dir, k, t); });
  if (!quiet) std::fprintf(stderr, "map-build tile: group %d: %zu tiles from %zu frames\n", group, tiles.size(), frames.size());
  return 0;
}

namespace {

/// The output's fragments, one per tile in the plan's (depth-first) order; a missing one is a
/// FileError naming its group and the command that builds it.
std::vector<std::string> fragmentsOf(const std::string& plan_dir, const TilePlan& plan, std::size_t output) {
  std::vector<std::string> paths;
  for (const PlannedTile& t : plan.tiles) {
    paths.push_back(plan_files::fragment(plan_dir, output, t.tile));
    if (!fs::exists(paths.back())) {
      throw FileError(paths.back(), "missing: tile group " + std::to_string(t.group) + " has not been built (map-build tile " + plan_dir +
                                        " --group " + std::to_string(t.group) + ")");
    }
  }
  return paths;
}

}  // namespace

int runMerge(const std::string& plan_dir, bool quiet) {
  const TilePlan plan = loadPlan(plan_dir);
  OutputCommit commit;
  for (std::size_t k = 0; k < plan.config.outputs.size(); ++k) {
    const std::string& out = plan.config.outputs[k];
    const std::string ext = fs::path(out).extension().string();
    const std::vector<std::string> paths = fragmentsOf(plan_dir, plan, k);
    if (ext == ".bt" || ext == ".ot") {
      for (std::size_t i = 0; i < paths.size(); ++i) {
        if (io::readOctreeFragmentHeader(paths[i]).tile != plan.tiles[i].tile) {
          throw FileError(paths[i], "holds another tile than the plan names for this file");
        }
      }
      const auto format = ext == ".bt" ? io::OctreeFileFormat::bt : io::OctreeFileFormat::ot;
      commit.namingOutputs([&] {
        io::mergeOctreeFragments(paths, format, plan.config.resolution, Eigen::Vector3d::Zero(), commit.temporaryFor(out));
      });
      continue;
    }
    MapCloud cloud;  // the occupied voxels only: a small part of the map
    for (const std::string& p : paths) appendCloudFragment(p, cloud);
    commit.namingOutputs([&] { writeCloudOutput(cloud, ext, commit.temporaryFor(out), plan.config); });
  }
  commit.commit();
  if (!quiet) {
    for (const std::string& out : plan.config.outputs) std::fprintf(stderr, "map-build merge: wrote %s\n", out.c_str());
  }
  return 0;
}

}  // namespace rangemap::app
