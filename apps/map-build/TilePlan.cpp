#include "TilePlan.h"

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace rangemap::app {
namespace {

constexpr const char* kPlanFormat = "rangemap tile plan";
constexpr int kPlanVersion = 1;

/// The pose as it is held (translation, rotation row by row): JSON's shortest round-trip
/// doubles give back the very bits, so tile jobs insert with the plan's poses exactly.
nlohmann::json poseJson(const Pose3D& p) {
  nlohmann::json j = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) j.push_back(p.translation()[i]);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) j.push_back(p.rotation()(r, c));
  }
  return j;
}

Pose3D poseOf(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 12) throw std::invalid_argument("a pose is 12 numbers");
  Eigen::Vector3d t;
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i) t[i] = j[std::size_t(i)].get<double>();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = j[std::size_t(3 + 3 * r + c)].get<double>();
  }
  return Pose3D(t, R);
}

void writeText(const std::string& path, const std::string& text) {
  writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

}  // namespace

std::vector<OctreeTile> TilePlan::tilesOf(int group) const {
  std::vector<OctreeTile> out;
  for (const PlannedTile& t : tiles) {
    if (t.group == group) out.push_back(t.tile);
  }
  return out;
}

nlohmann::json TilePlan::toJson() const {
  nlohmann::json fs = nlohmann::json::array(), ts = nlohmann::json::array();
  for (const PlannedFrame& f : frames) fs.push_back({{"index", f.index}, {"pose", poseJson(f.robot_pose)}, {"tiles", f.tiles}});
  for (const PlannedTile& t : tiles) {
    ts.push_back({{"depth", t.tile.depth}, {"code", t.tile.code}, {"cost", t.cost}, {"group", t.group}});
  }
  return {{"format", kPlanFormat}, {"version", kPlanVersion}, {"config", config.toJson()}, {"tile_depth", tile_depth},
          {"groups", groups}, {"summary", plan_summary}, {"frames", fs}, {"tiles", ts}};
}

TilePlan TilePlan::fromJson(const nlohmann::json& j) {
  if (!j.is_object() || j.value("format", "") != kPlanFormat) throw std::invalid_argument("not a rangemap tile plan");
  if (j.value("version", 0) != kPlanVersion) throw std::invalid_argument("a tile plan of another version");
  TilePlan p;
  try {
    p.config = MapBuildConfig::fromJson(j.at("config"));
    p.tile_depth = j.at("tile_depth").get<int>();
    p.groups = j.at("groups").get<int>();
    p.plan_summary = j.value("summary", nlohmann::json::object());
    for (const auto& t : j.at("tiles")) {
      p.tiles.push_back({{t.at("depth").get<int>(), t.at("code").get<std::uint64_t>()}, t.at("cost").get<double>(), t.at("group").get<int>()});
      if (p.tiles.back().group < 0 || p.tiles.back().group >= p.groups) throw std::invalid_argument("a tile's group is out of range");
    }
    for (const auto& f : j.at("frames")) {
      p.frames.push_back({f.at("index").get<std::size_t>(), poseOf(f.at("pose")), f.at("tiles").get<std::vector<std::uint32_t>>()});
      for (std::uint32_t t : p.frames.back().tiles) {
        if (t >= p.tiles.size()) throw std::invalid_argument("a frame's tile is out of range");
      }
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(e.what());
  }
  return p;
}

namespace plan_files {
std::string plan(const std::string& dir) { return (std::filesystem::path(dir) / "plan.json").string(); }
std::string request(const std::string& dir) { return (std::filesystem::path(dir) / "request.json").string(); }
std::string fragment(const std::string& dir, std::size_t output, const OctreeTile& tile) {
  char name[96];
  std::snprintf(name, sizeof name, "out%zu-d%d-%012llx.frag", output, tile.depth, static_cast<unsigned long long>(tile.code));
  return (std::filesystem::path(dir) / "fragments" / name).string();
}
std::string logs(const std::string& dir) { return (std::filesystem::path(dir) / "logs").string(); }
}  // namespace plan_files

TilePlan loadPlan(const std::string& dir) {
  const std::string path = plan_files::plan(dir);
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open the tile plan (run map-build plan first)");
  try {
    nlohmann::json j;
    in >> j;
    return TilePlan::fromJson(j);
  } catch (const std::exception& e) {
    throw FileError(path, std::string("not a usable tile plan: ") + e.what());
  }
}

void savePlan(const TilePlan& plan, const std::string& dir) {
  std::filesystem::create_directories(dir);
  writeText(plan_files::plan(dir), plan.toJson().dump() + "\n");
}

}  // namespace rangemap::app
