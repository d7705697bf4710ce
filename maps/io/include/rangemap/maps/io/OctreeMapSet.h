#pragma once

#include <rangemap/core/VoxelIndex.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/OccupancyOptions.h>
#include <rangemap/maps/VoxelMap.h>

#include <Eigen/Core>

#include <array>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace rangemap::io {

/// A map larger than OctoMap's 16-bit keys reach (±32768 voxels: ±1.6 km at 5 cm), as a folder of
/// OctoMap files: one .bt per super-tile of 2^15 voxels a side that holds any known voxel, each
/// with the super-tile's centre as its map origin (so OctoMap's tools read each one as a map of
/// its own, and rangemap's readers place it), and `index.json` naming the super-tiles, the
/// resolution and the map origin. Written as a whole: into a temporary folder renamed over
/// `folder`, so that an interrupted write leaves the old set. Throws FileError.
void writeOctreeMapSet(const VoxelMap& map, const std::string& folder);

/// A map set opened for queries: the index is read at once, each super-tile's .bt when a query
/// first reaches it (and kept). Queries take map-frame coordinates, as the map's did; they may
/// run concurrently.
class OctreeMapSet {
 public:
  /// Throws FileError naming the index or a file it lists that is missing or damaged.
  static OctreeMapSet open(const std::string& folder, const OctreeOptions& options = {});

  /// Occupied, free (as the .bt's maximum-likelihood leaves hold them) or unknown.
  Occupancy stateAt(const Eigen::Vector3d& p) const;
  /// The probability OctoMap's reader gives the voxel's leaf; nothing where it is unknown.
  std::optional<double> occupancyAt(const Eigen::Vector3d& p) const;

  double resolution() const { return resolution_; }
  const Eigen::Vector3d& mapOrigin() const { return origin_; }
  std::size_t superTileCount() const { return files_.size(); }
  /// Super-tiles read so far.
  std::size_t loadedCount() const;
  /// Voxels a side of a super-tile.
  static constexpr int kSuperTileVoxels = 1 << 15;

 private:
  /// The super-tiles read so far (behind a pointer: the set stays movable).
  struct Loaded {
    std::mutex mutex;
    std::map<std::array<int, 3>, std::shared_ptr<const OccupancyOctree>> trees;
  };
  /// The tree of the super-tile holding voxel `v` and the key of `v` in it; null where the set
  /// has no file.
  const OccupancyOctree* treeOf(const VoxelIndex& v, octomap::OcTreeKey& key) const;

  std::string folder_;
  OctreeOptions options_;
  double resolution_ = 0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  std::map<std::array<int, 3>, std::string> files_;  // super-tile → file
  std::unique_ptr<Loaded> loaded_ = std::make_unique<Loaded>();
};

}  // namespace rangemap::io
