#pragma once

#include "RayTracing.h"
#include "VoxelUpdateSet.h"

#include <rangemap/maps/CastScan.h>
#include <rangemap/maps/InsertStats.h>

#include <optional>

namespace rangemap {

class VoxelMap;

struct CastScan::Rays {
  const VoxelMap* caster = nullptr;  ///< whose options the rays were cast with
  InsertStats stats;
  std::optional<detail::VoxelUpdateSet> updates;  ///< none when the scan's origin lies outside the map
  detail::BandSums bands;                         ///< the range-uncertainty model's band voxels
};

}  // namespace rangemap
