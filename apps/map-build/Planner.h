#pragma once

#include "Config.h"
#include "TilePlan.h"

namespace rangemap::app {

/// Reads the input once, builds every frame's scan as the maps would take it, indexes the frames
/// by the tiles at `tiling.tile_depth` their rays may reach (the box of each ray's voxels, one
/// voxel wider, and the range model's band beyond the end point), estimates each tile's cost and
/// packs the tiles into `tiling.groups` groups of balanced cost (largest first, each to the
/// lightest group). Throws std::invalid_argument for options a tiled build cannot follow,
/// FileError for bad input.
TilePlan planTiles(const MapBuildConfig& config);

/// Throws std::invalid_argument unless the configuration can be built in tiles: .bt, .ot, .pcd,
/// .ply and .png outputs (clouds of --map voxel or octree), ray casting, no colour, no
/// --continue, a tile depth in 0..13.
void checkTileable(const MapBuildConfig& config);

}  // namespace rangemap::app
