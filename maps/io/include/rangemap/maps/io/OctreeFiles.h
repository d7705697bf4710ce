#pragma once

#include <rangemap/maps/ColourOctree.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/VoxelMap.h>

#include <string>

namespace rangemap::io {

/// OctoMap's binary .bt: the maximum-likelihood tree (free/occupied bits per node), as octovis
/// and OctoMap's tools read it. The tree itself is not changed. Atomic; throws FileError.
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

}  // namespace rangemap::io
