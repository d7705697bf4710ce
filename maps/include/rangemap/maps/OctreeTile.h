#pragma once

#include <rangemap/core/KeyBox.h>
#include <rangemap/core/VoxelIndex.h>
#include <rangemap/maps/OctreeScanUpdates.h>
#include <rangemap/maps/Scan.h>
#include <rangemap/maps/ScanUpdates.h>

#include <compare>
#include <optional>
#include <cstdint>
#include <span>
#include <vector>

namespace rangemap {

/// A node of OctoMap's key tree taken as a unit of work: the subtree of the node at `depth`
/// (0 the root, 16 a leaf), whose keys share their top `depth` bits. Occupancy parallelises by
/// space: each voxel's state depends only on the scans that reach it, so a tile can be built on
/// its own, and the tiles of a map are put together by merging their subtrees.
struct OctreeTile {
  static constexpr int kTreeDepth = 16;
  /// A tile holds whole blocks of 8×8×8 voxels (the maps' unit), so it is at most this deep.
  static constexpr int kMaxDepth = kTreeDepth - 3;

  int depth = 0;
  std::uint64_t code = 0;  ///< Morton code of the keys' top `depth` bits, in OctoMap's child order

  /// The tile at `depth` holding this voxel (map frame, origin at OctoMap's key 32768); nothing
  /// outside OctoMap's 16-bit keys.
  static std::optional<OctreeTile> containing(const VoxelIndex& voxel, int depth);
  /// The tiles at `depth` that overlap a box of voxels (its part inside OctoMap's keys).
  static std::vector<OctreeTile> overlapping(const KeyBox& voxels, int depth);

  /// The Morton code of the tile's first leaf: sorting by it sorts tiles of any depths in the
  /// tree's depth-first order.
  std::uint64_t firstLeafCode() const { return code << (3 * (kTreeDepth - depth)); }
  /// The tile of `depth` ≤ this one's depth that holds it.
  OctreeTile ancestor(int at_depth) const { return {at_depth, code >> (3 * (depth - at_depth))}; }
  /// Its eight children (depth + 1), in OctoMap's child order.
  OctreeTile child(unsigned i) const { return {depth + 1, (code << 3) | i}; }
  /// Its voxels (map frame).
  KeyBox voxels() const;

  auto operator<=>(const OctreeTile&) const = default;
};

/// The voxels one ray of a scan may update, as a box: from the origin's voxel to the end
/// point's, the ray cut at `max_range` (< 0: no limit) and carried on past the end point by
/// `band` metres (the range model's hits), one voxel wider on every side (the walk's rounding).
/// Map frame, origin at (0,0,0).
KeyBox rayReach(const Eigen::Vector3d& origin, Eigen::Vector3d end, double resolution, double max_range, double band = 0.0);

/// A set of tiles that do not overlap (of one or more depths): what one tile job builds.
class OctreeTileSet {
 public:
  explicit OctreeTileSet(std::vector<OctreeTile> tiles);
  bool contains(const VoxelIndex& voxel) const;
  /// Whether a box of voxels shares a voxel with one of the tiles.
  bool overlaps(const KeyBox& voxels) const;
  /// The tile of the set holding this voxel, if any.
  std::optional<OctreeTile> tileOf(const VoxelIndex& voxel) const;
  /// In depth-first order.
  const std::vector<OctreeTile>& tiles() const { return tiles_; }

 private:
  std::vector<OctreeTile> tiles_;
  std::vector<int> depths_;
};

/// Keeps the updates of a traced scan that fall in the tiles, and drops the rest: applying what
/// is left builds those tiles exactly as inserting the whole scan would, since each voxel's
/// update was decided for the whole scan when it was traced.
void keepOnlyTiles(ScanUpdates& updates, const OctreeTileSet& tiles);
void keepOnlyTiles(OctreeScanUpdates& updates, const OctreeTileSet& tiles);

/// The scan's rays that may reach the tiles (rayReach), and nothing else: a tile job traces
/// only these. Exact for every voxel in the tiles, as a ray updates only voxels of its box.
/// `band_per_sigma`: the range model's half-width in σ (0 with the point-hit model).
Scan raysReaching(const Scan& scan, const OctreeTileSet& tiles, double resolution, double max_range, double band_per_sigma);

}  // namespace rangemap
