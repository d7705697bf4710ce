// A tile job's side of MapSet: insertion restricted to its tiles, and the fragments it writes.
#include "MapSet.h"

#include "CloudFragments.h"

#include <rangemap/maps/io/OctreeTiles.h>

#include <filesystem>
#include <map>

namespace rangemap::app {

bool MapSet::insertInTiles(const Scan& whole, InsertStats& stats) {
  const double band = config_.sensor_model == "range" ? config_.sigma_extent : 0.0;
  const Scan scan = raysReaching(whole, *tiles_, config_.resolution, config_.max_range, band);
  bool changed = false;
  if (octree_) {
    InsertStats s;
    OctreeScanUpdates updates = octree_->traceScan(scan, &s);
    keepOnlyTiles(updates, *tiles_);
    changed |= octree_->applyScanUpdates(updates);
    octree_stats_ += s, stats += s;
  }
  if (voxels_) {
    InsertStats s;
    ScanUpdates updates = voxels_->traceScan(scan, &s);
    keepOnlyTiles(updates, *tiles_);
    changed |= voxels_->applyScanUpdates(updates);
    voxel_stats_ += s;
    if (!octree_) stats += s;
  }
  return changed;
}

void MapSet::writeFragments(const std::function<std::string(std::size_t, const OctreeTile&)>& path) const {
  std::optional<OccupancyOctree> converted;  // the voxel map as an OctoMap tree, for .ot
  std::optional<std::map<OctreeTile, std::vector<Eigen::Vector3f>>> clouds;  // occupied voxel centres by tile
  for (std::size_t k = 0; k < config_.outputs.size(); ++k) {
    const std::string ext = std::filesystem::path(config_.outputs[k]).extension().string();
    if (ext != ".bt" && ext != ".ot") {
      if (!clouds) clouds = occupiedCentresByTile();
      for (const OctreeTile& t : tiles_->tiles()) {
        const auto it = clouds->find(t);
        writeCloudFragment(it == clouds->end() ? std::vector<Eigen::Vector3f>{} : it->second, path(k, t));
      }
      continue;
    }
    std::vector<io::OctreeFragment> fragments;
    if (octree_) {
      fragments = ext == ".bt" ? io::btFragments(*octree_, *tiles_) : io::otFragments(*octree_, *tiles_);
    } else if (ext == ".bt") {
      fragments = io::btFragments(*voxels_, *tiles_);
    } else {
      if (!converted) converted.emplace(toOccupancyOctree(*voxels_));
      fragments = io::otFragments(*converted, *tiles_);
    }
    for (const io::OctreeFragment& f : fragments) io::writeOctreeFragment(f, path(k, f.tile));
  }
}

std::map<OctreeTile, std::vector<Eigen::Vector3f>> MapSet::occupiedCentresByTile() const {
  const MapCloud cloud = config_.map == "octree" ? occupiedVoxelCentres(*octree_) : occupiedVoxelCentres(*voxels_);
  std::map<OctreeTile, std::vector<Eigen::Vector3f>> out;
  const double inv = 1.0 / config_.resolution;
  for (const Eigen::Vector3f& p : cloud.points) {
    VoxelIndex v;
    if (!voxelIndexOf(p, inv, v)) continue;
    if (const std::optional<OctreeTile> t = tiles_->tileOf(v)) out[*t].push_back(p);
  }
  return out;
}

}  // namespace rangemap::app
