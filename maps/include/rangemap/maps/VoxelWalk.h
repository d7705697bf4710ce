#pragma once

#include <rangemap/core/VoxelIndex.h>

#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace rangemap {

/// The state of walkVoxels' integer walk: the current voxel, the end voxel, the steps left and
/// the parametric distances to the next border per axis.
struct VoxelWalk {
  VoxelIndex current, end;
  int steps = 0;
  int step[3] = {0, 0, 0};
  double t_max[3] = {0, 0, 0}, t_delta[3] = {0, 0, 0};
};

/// The walk from a's voxel ia to b's voxel ib (its first voxel is walk.current).
inline VoxelWalk startVoxelWalk(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double resolution, const VoxelIndex& ia,
                                const VoxelIndex& ib) {
  VoxelWalk w;
  w.current = ia;
  w.end = ib;
  const Eigen::Vector3d d = b - a;
  for (int i = 0; i < 3; ++i) {
    w.step[i] = ib[i] > ia[i] ? 1 : (ib[i] < ia[i] ? -1 : 0);
    w.steps += std::abs(ib[i] - ia[i]);
    if (w.step[i] != 0 && d[i] != 0.0) {
      const double border = (ia[i] + (w.step[i] > 0 ? 1 : 0)) * resolution;
      w.t_max[i] = (border - a[i]) / d[i];
      w.t_delta[i] = resolution / std::abs(d[i]);
    } else {
      w.t_max[i] = w.t_delta[i] = std::numeric_limits<double>::infinity();
    }
  }
  return w;
}

/// The axis of a walk's next step, from its distances to the next borders (tx, ty, tz) and which
/// axes have reached the end's coordinate: the axis whose border is nearest, or, when rounding
/// picks one that has reached it, the first that has not.
inline int nextWalkAxis(double tx, double ty, double tz, bool x_at_end, bool y_at_end, bool z_at_end) {
  const int dim = tx < ty ? (tx < tz ? 0 : 2) : (ty < tz ? 1 : 2);
  const bool at_end[3] = {x_at_end, y_at_end, z_at_end};
  if (!at_end[dim]) return dim;
  return !x_at_end ? 0 : (!y_at_end ? 1 : 2);
}

/// One step to the next voxel (call only while walk.steps > 0), along nextWalkAxis.
inline void stepVoxelWalk(VoxelWalk& w) {
  const int dim = nextWalkAxis(w.t_max[0], w.t_max[1], w.t_max[2], w.current[0] == w.end[0], w.current[1] == w.end[1],
                               w.current[2] == w.end[2]);
  w.current[dim] += w.step[dim];
  w.t_max[dim] += w.t_delta[dim];
  --w.steps;
}

/// The voxels a segment crosses from a's voxel to b's voxel, both included, visited in order by
/// an exact integer walk (Amanatides & Woo with the step count fixed in advance, so it always
/// ends in b's voxel). visit(index) returns false to stop early; the function returns whether
/// the walk reached b.
template <class Visit>
bool walkVoxels(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double resolution, const VoxelIndex& ia,
                const VoxelIndex& ib, Visit&& visit) {
  VoxelWalk w = startVoxelWalk(a, b, resolution, ia, ib);
  if (!visit(w.current)) return false;
  while (w.steps > 0) {
    stepVoxelWalk(w);
    if (!visit(w.current)) return false;
  }
  return true;
}

}  // namespace rangemap
