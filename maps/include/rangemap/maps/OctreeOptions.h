#pragma once

#include <rangemap/maps/OccupancyOptions.h>

namespace rangemap {

/// The options of the OctoMap octrees (OccupancyOctree, ColourOctree).
struct OctreeOptions {
  OccupancyOptions occupancy;
  /// End points in the same voxel count once and rays end at voxel centres (OctoMap's
  /// insertPointCloud with discretize = true). Off by default, as in OctoMap.
  bool discretize = false;
  /// Threads an insertion traces rays on; 0: all of the caller's arena.
  int threads = 0;
};

}  // namespace rangemap
