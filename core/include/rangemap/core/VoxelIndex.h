#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

namespace rangemap {

/// Integer voxel coordinates: voxel i covers [i·res, (i+1)·res) on each axis.
using VoxelIndex = Eigen::Vector3i;

/// floor(v) for v within int's range (checked by the caller), by truncation: std::floor is a
/// library sequence on baseline x86-64 (no SSE4.1), and callers run it per point or per voxel.
inline int floorToInt(double v) {
  const int t = static_cast<int>(v);
  return t - (v < double(t));
}

/// The centre of voxel `index` at this resolution.
inline Eigen::Vector3d voxelCentre(const VoxelIndex& index, double resolution) {
  return (index.cast<double>().array() + 0.5) * resolution;
}

/// floor(p / res) per axis. Returns false (leaving `out` unspecified) for a non-finite point or
/// one beyond ±2²⁰ voxels (±52 km at 5 cm), the range VoxelMap can address.
template <class Scalar>
bool voxelIndexOf(const Eigen::Matrix<Scalar, 3, 1>& p, double inv_resolution, VoxelIndex& out) {
  constexpr double kLimit = double(1 << 20);
  for (int i = 0; i < 3; ++i) {
    const double v = double(p[i]) * inv_resolution;
    if (!(v >= 1 - kLimit && v < kLimit)) return false;
    out[i] = floorToInt(v);
  }
  return true;
}

}  // namespace rangemap
