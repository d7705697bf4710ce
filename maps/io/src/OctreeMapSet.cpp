// Map sets: maps beyond OctoMap's keys as one .bt per super-tile and an index.
#include <rangemap/maps/io/OctreeMapSet.h>

#include "VoxelMapBt.h"

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>
#include <rangemap/maps/io/OctreeFiles.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <unistd.h>

namespace rangemap::io {
namespace {

namespace fs = std::filesystem;
constexpr int kS = OctreeMapSet::kSuperTileVoxels;
constexpr const char* kFormat = "rangemap octree map set";

int floorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

std::array<int, 3> superTileOf(const VoxelIndex& v) { return {floorDiv(v.x(), kS), floorDiv(v.y(), kS), floorDiv(v.z(), kS)}; }

VoxelIndex centreOf(const std::array<int, 3>& t) { return {t[0] * kS + kS / 2, t[1] * kS + kS / 2, t[2] * kS + kS / 2}; }

std::string fileName(const std::array<int, 3>& t) {
  return "tile_" + std::to_string(t[0]) + "_" + std::to_string(t[1]) + "_" + std::to_string(t[2]) + ".bt";
}

/// Replaces `folder` by `built` (a sibling): the old one is moved aside first and removed last.
void replaceFolder(const fs::path& built, const fs::path& folder) {
  const fs::path old = folder.string() + ".old-" + std::to_string(::getpid());
  std::error_code ec;
  const bool had = fs::exists(folder);
  if (had) fs::rename(folder, old, ec);
  if (ec) throw FileError(folder.string(), "cannot move the old map set aside: " + ec.message());
  fs::rename(built, folder, ec);
  if (ec) {
    if (had) fs::rename(old, folder);
    throw FileError(folder.string(), "cannot move the new map set into place: " + ec.message());
  }
  if (had) fs::remove_all(old, ec);
}

}  // namespace

void writeOctreeMapSet(const VoxelMap& map, const std::string& folder) {
  std::set<std::array<int, 3>> tiles;
  map.forEachBlock([&](const VoxelIndex& first, const VoxelMap::Block& block) {
    if (block.anyKnown()) tiles.insert(superTileOf(first));
  });
  const fs::path target = fs::absolute(folder);
  const fs::path built = target.string() + ".tmp-" + std::to_string(::getpid());
  fs::remove_all(built);
  fs::create_directories(built);
  try {
    nlohmann::json index = {{"format", kFormat}, {"version", 1}, {"resolution", map.resolution()},
                            {"map_origin", {map.mapOrigin().x(), map.mapOrigin().y(), map.mapOrigin().z()}},
                            {"super_tile_voxels", kS}, {"tiles", nlohmann::json::array()}};
    for (const auto& t : tiles) {
      const VoxelIndex lo(t[0] * kS, t[1] * kS, t[2] * kS);
      const KeyBox region{lo, lo.array() + (kS - 1)};
      detail::writeVoxelMapBt(map, (built / fileName(t)).string(), centreOf(t), &region, nullptr);
      index["tiles"].push_back({{"index", t}, {"file", fileName(t)}});
    }
    const std::string text = index.dump(2) + "\n";
    writeFileAtomically((built / "index.json").string(), std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
    replaceFolder(built, target);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(built, ec);
    throw;
  }
}

OctreeMapSet OctreeMapSet::open(const std::string& folder, const OctreeOptions& options) {
  const std::string path = (fs::path(folder) / "index.json").string();
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open the map set's index");
  OctreeMapSet set;
  set.folder_ = folder;
  set.options_ = options;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.value("format", "") != kFormat || j.value("version", 0) != 1) throw std::invalid_argument("not a rangemap map set (version 1)");
    if (j.at("super_tile_voxels").get<int>() != kS) throw std::invalid_argument("super-tiles of another size");
    set.resolution_ = j.at("resolution").get<double>();
    if (!(std::isfinite(set.resolution_) && set.resolution_ > 0)) throw std::invalid_argument("resolution must be > 0");
    const auto o = j.at("map_origin").get<std::vector<double>>();
    if (o.size() != 3) throw std::invalid_argument("map_origin is 3 numbers");
    set.origin_ = Eigen::Vector3d(o[0], o[1], o[2]);
    for (const auto& t : j.at("tiles")) {
      const auto index = t.at("index").get<std::array<int, 3>>();
      const std::string file = t.at("file").get<std::string>();
      if (file.find('/') != std::string::npos || file != fileName(index)) throw std::invalid_argument("a super-tile's file is not its own: " + file);
      set.files_[index] = file;
    }
  } catch (const std::exception& e) {
    throw FileError(path, std::string("damaged map set index: ") + e.what());
  }
  for (const auto& [index, file] : set.files_) {
    if (!fs::exists(fs::path(folder) / file)) throw FileError((fs::path(folder) / file).string(), "listed in the map set's index but missing");
  }
  return set;
}

std::size_t OctreeMapSet::loadedCount() const {
  const std::lock_guard<std::mutex> lock(loaded_->mutex);
  return loaded_->trees.size();
}

const OccupancyOctree* OctreeMapSet::treeOf(const VoxelIndex& v, octomap::OcTreeKey& key) const {
  const std::array<int, 3> t = superTileOf(v);
  const auto file = files_.find(t);
  if (file == files_.end()) return nullptr;
  const VoxelIndex k = v - centreOf(t) + VoxelIndex::Constant(1 << 15);
  key = octomap::OcTreeKey(octomap::key_type(k.x()), octomap::key_type(k.y()), octomap::key_type(k.z()));
  const std::lock_guard<std::mutex> lock(loaded_->mutex);
  auto& tree = loaded_->trees[t];
  if (!tree) tree = std::make_shared<const OccupancyOctree>(readBt((fs::path(folder_) / file->second).string(), options_));
  return tree.get();
}

Occupancy OctreeMapSet::stateAt(const Eigen::Vector3d& p) const {
  VoxelIndex v;
  if (!voxelIndexOf(p, 1.0 / resolution_, v)) return Occupancy::unknown;
  octomap::OcTreeKey key;
  const OccupancyOctree* tree = treeOf(v, key);
  if (!tree) return Occupancy::unknown;
  const octomap::OcTreeNode* node = tree->octree().search(key);
  if (!node) return Occupancy::unknown;
  return tree->octree().isNodeOccupied(node) ? Occupancy::occupied : Occupancy::free;
}

std::optional<double> OctreeMapSet::occupancyAt(const Eigen::Vector3d& p) const {
  VoxelIndex v;
  if (!voxelIndexOf(p, 1.0 / resolution_, v)) return std::nullopt;
  octomap::OcTreeKey key;
  const OccupancyOctree* tree = treeOf(v, key);
  if (!tree) return std::nullopt;
  const octomap::OcTreeNode* node = tree->octree().search(key);
  if (!node) return std::nullopt;
  return node->getOccupancy();
}

}  // namespace rangemap::io
