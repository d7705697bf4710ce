#pragma once

#include <rangemap/core/KeyBox.h>
#include <rangemap/maps/VoxelMap.h>

#include <string>

namespace rangemap::io::detail {

/// The .bt of a voxel map's blocks inside `region` (all when null), with voxel `centre` at
/// OctoMap's key 32768 and the map origin moved there (in the header's comment): the file of a
/// part of a map too large for OctoMap's keys. Voxels whose keys do not fit are counted in
/// `skipped`.
void writeVoxelMapBt(const VoxelMap& map, const std::string& path, const VoxelIndex& centre, const KeyBox* region, std::size_t* skipped);

}  // namespace rangemap::io::detail
