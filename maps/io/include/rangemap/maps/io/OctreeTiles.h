#pragma once

#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/OctreeTile.h>
#include <rangemap/maps/VoxelMap.h>

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace rangemap::io {

/// Which OctoMap file a fragment belongs to.
enum class OctreeFileFormat : std::uint8_t {
  bt,  ///< binary: two bits per child
  ot,  ///< full: every node's log-odds
};

/// What one tile contributes to an OctoMap file: the node stream of its subtree, and what the
/// levels above need to know of the tile's node to put the file together (mergeOctreeFragments).
/// The subtree is exactly the one the whole map's tree holds under that node.
struct OctreeFragment {
  OctreeFileFormat format = OctreeFileFormat::bt;
  OctreeTile tile;
  double resolution = 0.0;
  bool exists = false;    ///< any voxel of the tile is known
  bool leaf = false;      ///< the tile's node is a leaf (all its voxels pruned into one)
  bool occupied = false;  ///< of a leaf
  float log_odds = 0.0f;  ///< the node's value: a leaf's, or an inner node's maximum child
  std::uint64_t nodes = 0;  ///< nodes of the subtree, its own included
  /// The subtree in OctoMap's pre-order, the tile's node included: its child codes (.bt; nothing
  /// for a leaf) or its value and child flags (.ot).
  std::string bytes;
};

/// The .bt fragments of a voxel map for each tile of the set: what writeBt(map) holds under their
/// nodes (the map is assumed to hold nothing outside them).
std::vector<OctreeFragment> btFragments(const VoxelMap& map, const OctreeTileSet& tiles);
/// The .bt and .ot fragments of an octree's tiles (what writeBt / writeOt hold under them).
std::vector<OctreeFragment> btFragments(const OccupancyOctree& map, const OctreeTileSet& tiles);
std::vector<OctreeFragment> otFragments(const OccupancyOctree& map, const OctreeTileSet& tiles);

/// A fragment as a file (atomic; throws FileError), and read back: a damaged or truncated
/// fragment is a FileError naming the file and the offset.
void writeOctreeFragment(const OctreeFragment& fragment, const std::string& path);
/// The fragment without its node stream (`bytes` empty), read from the start of the file.
OctreeFragment readOctreeFragmentHeader(const std::string& path);
OctreeFragment readOctreeFragment(const std::string& path);

/// Writes the OctoMap file of the whole map from the fragment files of tiles that cover
/// everything it holds (any depths, not overlapping): byte for byte what writeBt / writeOt of
/// the single map gives, including the pruning of nodes above the tiles (a node collapses when
/// its eight children are leaves of equal log-odds, as OctoMap prunes). Only the levels above the
/// tiles are held in memory; the fragments' node streams are copied one at a time. Atomic.
/// Throws FileError for a damaged fragment or one of another format or resolution,
/// std::invalid_argument for overlapping tiles.
void mergeOctreeFragments(const std::vector<std::string>& fragment_paths, OctreeFileFormat format, double resolution,
                          const Eigen::Vector3d& map_origin, const std::string& path);

}  // namespace rangemap::io
