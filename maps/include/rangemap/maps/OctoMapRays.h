#pragma once

#include <cstddef>  // OcTreeKey.h is not self-contained
#include <cstdint>
#include <vector>
#include <octomap/OcTreeKey.h>
#include <octomap/octomap_types.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace rangemap {

/// OctoMap's key arithmetic for a tree of depth 16 at the given resolution: key = floor(c/res)
/// + 32768 per axis, voxel centre = (key − 32768 + 0.5)·res. Reproduced with the same
/// double-precision operations so that keys match OctoMap's bit for bit.
class OctoMapKeying {
 public:
  static constexpr int kTreeMaxVal = 32768;

  explicit OctoMapKeying(double resolution) : resolution_(resolution), factor_(1.0 / resolution) {}

  double resolution() const { return resolution_; }

  bool coordToKeyChecked(double coordinate, octomap::key_type& key) const {
    const double scaled = std::floor(factor_ * coordinate);
    // Reject before the int conversion, which is undefined for huge values.
    if (!(scaled >= -kTreeMaxVal && scaled < kTreeMaxVal)) return false;
    key = static_cast<octomap::key_type>(static_cast<int>(scaled) + kTreeMaxVal);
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

  /// Calls visit(key) for every key octomap::OcTree::computeRayKeys(origin, end) would return
  /// (the voxels a ray crosses from origin's voxel up to, not including, end's voxel), in the
  /// same order, with the same 3D-DDA (Amanatides & Woo) arithmetic, but without OctoMap's
  /// 100000-key buffer limit. Returns false, visiting nothing, when origin or end is outside the
  /// key range (where OctoMap warns and returns false).
  template <class Visit>
  bool forEachRayKey(const octomap::point3d& origin, const octomap::point3d& end, Visit&& visit) const {
    octomap::OcTreeKey key_origin, key_end;
    if (!coordToKeyChecked(origin, key_origin) || !coordToKeyChecked(end, key_end)) return false;
    if (key_origin == key_end) return true;
    visit(key_origin);

    octomap::point3d direction = end - origin;
    const float length = static_cast<float>(direction.norm());
    direction /= length;

    int step[3];
    double t_max[3];
    double t_delta[3];
    octomap::OcTreeKey current = key_origin;
    for (unsigned i = 0; i < 3; ++i) {
      step[i] = direction(i) > 0.0 ? 1 : (direction(i) < 0.0 ? -1 : 0);
      if (step[i] != 0) {
        double border = keyToCoord(current[i]);
        border += static_cast<float>(step[i] * resolution_ * 0.5);
        t_max[i] = (border - origin(i)) / direction(i);
        t_delta[i] = resolution_ / std::fabs(direction(i));
      } else {
        t_max[i] = std::numeric_limits<double>::max();
        t_delta[i] = std::numeric_limits<double>::max();
      }
    }
    while (true) {
      unsigned dim;
      if (t_max[0] < t_max[1]) {
        dim = t_max[0] < t_max[2] ? 0 : 2;
      } else {
        dim = t_max[1] < t_max[2] ? 1 : 2;
      }
      current[dim] = static_cast<octomap::key_type>(current[dim] + step[dim]);
      t_max[dim] += t_delta[dim];
      if (current == key_end) return true;
      // Past the ray's length without meeting end's voxel (rounding): OctoMap stops here too.
      if (std::min(std::min(t_max[0], t_max[1]), t_max[2]) > length) return true;
      visit(current);
    }
  }

 private:
  double resolution_;
  double factor_;
};

}  // namespace rangemap
