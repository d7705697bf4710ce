#pragma once

#include <rangemap/maps/ColourOctree.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/VoxelMap.h>

#include <string>

namespace rangemap::io {

/// OctoMap's binary .bt: the maximum-likelihood tree (free/occupied bits per node), as octovis
/// and OctoMap's tools read it. The tree itself is not changed. Atomic; throws FileError.
///
/// Every writer here puts a map origin other than (0,0,0) in a header comment,
/// "# rangemap map_origin x y z" (17 significant digits), which OctoMap's readers skip and
/// rangemap's readers restore; a map at the origin gives exactly OctoMap's bytes.
void writeBt(const OccupancyOctree& map, const std::string& path);
/// .bt of a colour tree: occupancy only (.bt cannot hold colour).
void writeBt(const ColourOctree& map, const std::string& path);
/// .bt of a voxel map: byte for byte what writeBt(toOccupancyOctree(map)) writes, without
/// building the tree. Voxels outside OctoMap's key range are left out (counted in `skipped`).
void writeBt(const VoxelMap& map, const std::string& path, std::size_t* skipped = nullptr);
/// OctoMap's full .ot: log-odds per node and the tree class ("OcTree"). Atomic.
void writeOt(const OccupancyOctree& map, const std::string& path);
/// .ot of a colour tree ("ColorOcTree"): log-odds and colours. Atomic.
void writeOt(const ColourOctree& map, const std::string& path);
/// .ot of a voxel map: byte for byte what writeOt(toOccupancyOctree(map)) writes, streamed from
/// the blocks without building the tree. Voxels outside OctoMap's key range are left out
/// (counted in `skipped`).
void writeOt(const VoxelMap& map, const std::string& path, std::size_t* skipped = nullptr);


/// Reads OctoMap's .bt (plain or gzip) into an occupancy octree as OctoMap's readBinary does:
/// occupied leaves at the clamping maximum, free ones at the minimum. The probabilities come
/// from `options`, the resolution from the file, the map origin from rangemap's header comment
/// (zero without one).
/// Every byte is checked before OctoMap's own reader sees it (it trusts its input): a truncated
/// or corrupt file is a FileError naming the file and the byte offset, never a crash. Files of
/// a ColorOcTree give their occupancy. Insertion can continue on the result.
OccupancyOctree readBt(const std::string& path, const OctreeOptions& options = {});
/// Reads OctoMap's full .ot of an OcTree: every node's log-odds as written, so that writing it
/// again gives the same bytes and insertion continues exactly where the writer stopped.
OccupancyOctree readOt(const std::string& path, const OctreeOptions& options = {});
/// Reads the .ot of a ColorOcTree: log-odds and colours.
ColourOctree readColourOt(const std::string& path, const OctreeOptions& options = {});

}  // namespace rangemap::io
