#pragma once

#include <rangemap/core/VoxelIndex.h>

#include <Eigen/Core>

namespace rangemap {

/// One ray a voxel map casts from a scan's origin: its end (cut at max range or not, the voxel
/// centre when end points are discretized), the end's voxel, whether the end is a hit, and the
/// range σ of the uncertainty model (0: a point hit).
struct RayEnd {
  Eigen::Vector3d end;
  VoxelIndex index;
  bool hit;
  float sigma;
};

}  // namespace rangemap
