#pragma once

#include <cstddef>  // OcTreeKey.h is not self-contained
#include <cstdint>
#include <vector>
#include <octomap/OcTreeKey.h>
#include <octomap/octomap_types.h>
#include <rangemap/core/VoxelIndex.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>

namespace rangemap {

/// An OctoMap key as a voxel index of the key grid (key k on an axis is index k there, so that
/// voxel-index code — bit sets, key boxes, Morton codes — works on keys unchanged).
inline VoxelIndex voxelIndexOfKey(const octomap::OcTreeKey& key) { return {key[0], key[1], key[2]}; }

/// The key of a key-grid voxel index; each coordinate must lie in [0, 65535].
inline octomap::OcTreeKey keyOfVoxelIndex(const VoxelIndex& index) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(index.x()), static_cast<octomap::key_type>(index.y()),
                            static_cast<octomap::key_type>(index.z()));
}

/// OctoMap's key arithmetic for a tree of depth 16 at the given resolution: key = floor(c/res)
/// + 32768 per axis, voxel centre = (key − 32768 + 0.5)·res. Reproduced with the same
/// double-precision operations so that keys match OctoMap's bit for bit.
class OctoMapKeying {
 public:
  static constexpr int kTreeMaxVal = 32768;

  explicit OctoMapKeying(double resolution) : resolution_(resolution), factor_(1.0 / resolution) {}

  double resolution() const { return resolution_; }

  bool coordToKeyChecked(double coordinate, octomap::key_type& key) const {
    const double scaled = factor_ * coordinate;
    // floor(scaled) is in [−32768, 32768) exactly when scaled is. Rejected before the int
    // conversion, which is undefined for huge values.
    if (!(scaled >= -kTreeMaxVal && scaled < kTreeMaxVal)) return false;
    key = static_cast<octomap::key_type>(floorToInt(scaled) + kTreeMaxVal);
    return true;
  }

  bool coordToKeyChecked(const octomap::point3d& p, octomap::OcTreeKey& key) const {
    return coordToKeyChecked(p(0), key[0]) && coordToKeyChecked(p(1), key[1]) &&
           coordToKeyChecked(p(2), key[2]);
  }

  double keyToCoord(octomap::key_type key) const {
    return (static_cast<double>(static_cast<int>(key) - kTreeMaxVal) + 0.5) * resolution_;
  }

  octomap::point3d keyToCoord(const octomap::OcTreeKey& key) const {
    return octomap::point3d(static_cast<float>(keyToCoord(key[0])), static_cast<float>(keyToCoord(key[1])),
                            static_cast<float>(keyToCoord(key[2])));
  }

  /// OctoMap's 3D-DDA state of one ray after computeRayKeys' set-up: the current key, the end
  /// key, the step per axis and the parametric distances, all computed exactly as OctoMap does.
  struct RayWalk {
    octomap::OcTreeKey current, end;
    int step[3] = {0, 0, 0};
    double t_max[3] = {0, 0, 0}, t_delta[3] = {0, 0, 0};
    float length = 0;
    /// How many steps the walk takes, when that is sure: its end point lies inside the end's
    /// voxel by more than the walk can err (sureEndMargin), so the walk ends by meeting that
    /// voxel after one step per border between the two keys, never by its length. 0 otherwise
    /// (then only stepping tells where it ends).
    std::uint32_t steps = 0;
  };

  /// The margin, in voxels, by which a ray's end must lie inside its voxel on every axis for
  /// RayWalk::steps: 1e-5 of the ray's length in voxels, plus 1e-5. A walk's float direction
  /// and length put its line within about 4e-7 of the length of the end point, its borders lie
  /// within 1e-7 of a voxel of OctoMap's key borders (a float half voxel), and its double
  /// distances err by far less: the margin is some 25 times what it must cover. A ray falls
  /// inside it with a chance of about six margins: at 5 cm, 0.2% to 0.4% of rays 1.5-3 m long.
  double sureEndMargin(float length) const { return 1e-5 * (static_cast<double>(length) * factor_ + 1.0); }

  /// RayWalk::steps for a walk whose start and end keys differ: the number of borders between
  /// them when the end point lies inside its voxel by sureEndMargin on every axis, else 0.
  std::uint32_t sureSteps(const octomap::point3d& end, const RayWalk& walk) const {
    const double margin = sureEndMargin(walk.length);
    std::uint32_t steps = 0;
    for (unsigned i = 0; i < 3; ++i) {
      const double scaled = factor_ * end(i);
      const double inside = scaled - std::floor(scaled);
      if (!(inside > margin && inside < 1.0 - margin)) return 0;
      steps += static_cast<std::uint32_t>(std::abs(int(walk.end[i]) - int(walk.current[i])));
    }
    return steps;
  }

  /// computeRayKeys' set-up for the ray origin → end. False when origin or end is outside the
  /// key range (OctoMap warns and returns no keys); `walk.current == walk.end` when the ray
  /// stays in one voxel (no keys). Otherwise the first key is walk.current, and nextRayKey
  /// gives the rest.
  bool startRay(const octomap::point3d& origin, const octomap::point3d& end, RayWalk& walk) const {
    walk.steps = 0;
    if (!coordToKeyChecked(origin, walk.current) || !coordToKeyChecked(end, walk.end)) return false;
    if (walk.current == walk.end) return true;
    octomap::point3d direction = end - origin;
    walk.length = static_cast<float>(direction.norm());
    direction /= walk.length;
    for (unsigned i = 0; i < 3; ++i) {
      walk.step[i] = direction(i) > 0.0 ? 1 : (direction(i) < 0.0 ? -1 : 0);
      if (walk.step[i] != 0) {
        double border = keyToCoord(walk.current[i]);
        border += static_cast<float>(walk.step[i] * resolution_ * 0.5);
        walk.t_max[i] = (border - origin(i)) / direction(i);
        walk.t_delta[i] = resolution_ / std::fabs(direction(i));
      } else {
        walk.t_max[i] = std::numeric_limits<double>::max();
        walk.t_delta[i] = std::numeric_limits<double>::max();
      }
    }
    walk.steps = sureSteps(end, walk);
    return true;
  }

  /// One DDA step: false when the walk is over (it met the end voxel, or went past the ray's
  /// length through rounding, where OctoMap stops too); otherwise walk.current is the next key.
  static bool nextRayKey(RayWalk& walk) {
    unsigned dim;
    if (walk.t_max[0] < walk.t_max[1]) {
      dim = walk.t_max[0] < walk.t_max[2] ? 0 : 2;
    } else {
      dim = walk.t_max[1] < walk.t_max[2] ? 1 : 2;
    }
    walk.current[dim] = static_cast<octomap::key_type>(walk.current[dim] + walk.step[dim]);
    walk.t_max[dim] += walk.t_delta[dim];
    if (walk.current == walk.end) return false;
    return std::min(std::min(walk.t_max[0], walk.t_max[1]), walk.t_max[2]) <= walk.length;
  }

  /// Calls visit(key) for every key octomap::OcTree::computeRayKeys(origin, end) would return
  /// (the voxels a ray crosses from origin's voxel up to, not including, end's voxel), in the
  /// same order, with the same 3D-DDA (Amanatides & Woo) arithmetic, but without OctoMap's
  /// 100000-key buffer limit. Returns false, visiting nothing, when origin or end is outside the
  /// key range (where OctoMap warns and returns false).
  template <class Visit>
  bool forEachRayKey(const octomap::point3d& origin, const octomap::point3d& end, Visit&& visit) const {
    RayWalk walk;
    if (!startRay(origin, end, walk)) return false;
    if (walk.current == walk.end) return true;
    visit(walk.current);
    while (nextRayKey(walk)) visit(walk.current);
    return true;
  }

 private:
  double resolution_;
  double factor_;
};

}  // namespace rangemap
