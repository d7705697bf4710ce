#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>

#include <Eigen/Core>

namespace rangemap {

/// Integer voxel coordinates: voxel i covers [i·res, (i+1)·res) on each axis.
using VoxelIndex = Eigen::Vector3i;

/// floor(p / res) per axis. Returns false (leaving `out` unspecified) for a non-finite point or
/// one beyond ±2²⁰ voxels (±52 km at 5 cm), the range VoxelMap can address.
template <class Scalar>
bool voxelIndexOf(const Eigen::Matrix<Scalar, 3, 1>& p, double inv_resolution, VoxelIndex& out) {
  constexpr double kLimit = double(1 << 20);
  for (int i = 0; i < 3; ++i) {
    const double v = double(p[i]) * inv_resolution;
    if (!(v >= 1 - kLimit && v < kLimit)) return false;
    // floor by truncation: std::floor is a library sequence on baseline x86-64 (no SSE4.1),
    // and this runs once per point.
    const int t = static_cast<int>(v);
    out[i] = t - (v < double(t));
  }
  return true;
}

/// The voxels a segment crosses from a's voxel to b's voxel, both included, visited in order by
/// an exact integer walk (Amanatides & Woo with the step count fixed in advance, so it always
/// ends in b's voxel). visit(index) returns false to stop early; the function returns whether
/// the walk reached b.
template <class Visit>
bool walkVoxels(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double resolution, const VoxelIndex& ia,
                const VoxelIndex& ib, Visit&& visit) {
  VoxelIndex cur = ia;
  const Eigen::Vector3d d = b - a;
  int step[3];
  double t_max[3], t_delta[3];
  int steps = 0;
  for (int i = 0; i < 3; ++i) {
    step[i] = ib[i] > ia[i] ? 1 : (ib[i] < ia[i] ? -1 : 0);
    steps += std::abs(ib[i] - ia[i]);
    if (step[i] != 0 && d[i] != 0.0) {
      const double border = (ia[i] + (step[i] > 0 ? 1 : 0)) * resolution;
      t_max[i] = (border - a[i]) / d[i];
      t_delta[i] = resolution / std::abs(d[i]);
    } else {
      t_max[i] = t_delta[i] = std::numeric_limits<double>::infinity();
    }
  }
  if (!visit(cur)) return false;
  for (int s = 0; s < steps; ++s) {
    int dim = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    // Rounding may pick an axis that has already reached b's coordinate; take one that has not.
    if (cur[dim] == ib[dim]) {
      dim = cur[0] != ib[0] ? 0 : (cur[1] != ib[1] ? 1 : 2);
    }
    cur[dim] += step[dim];
    t_max[dim] += t_delta[dim];
    if (!visit(cur)) return false;
  }
  return true;
}

}  // namespace rangemap
