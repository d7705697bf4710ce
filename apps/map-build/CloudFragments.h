#pragma once

#include "Config.h"

#include <rangemap/maps/VoxelCloud.h>

#include <string>

namespace rangemap::app {

// The occupied voxel centres of one tile, as a tile job hands them to the merge of .pcd, .ply
// and .png outputs: a header, the count, float x y z per point, and an FNV-1a checksum.

/// Writes the points (map frame) atomically; throws FileError.
void writeCloudFragment(const std::vector<Eigen::Vector3f>& points, const std::string& path);
/// Appends the fragment's points to `cloud`; throws FileError naming a damaged or truncated file.
void appendCloudFragment(const std::string& path, MapCloud& cloud);

/// Writes a cloud in the format of the output's extension (.pcd, .ply, .png), with the
/// configuration's encodings: what map-build writes for a cloud, tiled or not.
void writeCloudOutput(const MapCloud& cloud, const std::string& extension, const std::string& path, const MapBuildConfig& config);

}  // namespace rangemap::app
