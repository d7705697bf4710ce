#pragma once

#include "RayTracing.h"
#include "VoxelUpdateSet.h"

#include <rangemap/maps/CastScan.h>
#include <rangemap/maps/InsertStats.h>
#include <rangemap/maps/OccupancyOptions.h>

#include <optional>

namespace rangemap {

struct CastScan::Rays {
  /// The options the rays were cast with: a map with the same ones may apply them.
  OccupancyOptions occupancy;
  bool discretize = true;
  InsertStats stats;
  std::optional<detail::VoxelUpdateSet> updates;  ///< none when the scan's origin lies outside the map
  detail::BandSums bands;                         ///< the range-uncertainty model's band voxels
};

}  // namespace rangemap
