#pragma once

#include <rangemap/maps/Scan.h>

#include <algorithm>
#include <cmath>

namespace rangemap::test {

/// End points on the walls, floor and ceiling of an axis-aligned room [−hx, hx]×[−hy, hy]×[floor_z, h]
/// seen from `origin` inside it, along a grid of directions covering a sphere: long rays
/// (about half the room size in voxels) in every direction.
inline Scan roomScan(const Eigen::Vector3f& origin, float hx, float hy, float h, int n_azimuth, int n_elevation,
                     float floor_z = 0.0f) {
  Scan scan;
  scan.origin = origin;
  for (int i = 0; i < n_elevation; ++i) {
    const float el = -1.45f + 2.9f * (static_cast<float>(i) + 0.5f) / static_cast<float>(n_elevation);
    for (int j = 0; j < n_azimuth; ++j) {
      const float az = 6.2831853f * (static_cast<float>(j) + 0.37f) / static_cast<float>(n_azimuth);
      const Eigen::Vector3f d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      float t = 1e9f;
      const float bounds[3][2] = {{-hx, hx}, {-hy, hy}, {floor_z, h}};
      for (int k = 0; k < 3; ++k) {
        if (d[k] > 1e-6f) t = std::min(t, (bounds[k][1] - origin[k]) / d[k]);
        if (d[k] < -1e-6f) t = std::min(t, (bounds[k][0] - origin[k]) / d[k]);
      }
      scan.points.push_back(origin + t * d);
    }
  }
  return scan;
}

/// A synthetic 640×480 depth frame from the middle of a 10 m × 8 m × 3 m room, camera looking
/// along +X, as world points: rays of 2–5 m, about 100 voxels each at 5 cm.
inline Scan roomCameraScan() {
  Scan scan;
  scan.origin = Eigen::Vector3f(0.3f, -0.2f, 1.4f);
  const float fx = 320.0f, cx = 319.5f, cy = 239.5f;
  for (int r = 0; r < 480; ++r) {
    for (int c = 0; c < 640; ++c) {
      const Eigen::Vector3f d = Eigen::Vector3f(1.0f, (cx - float(c)) / fx, (cy - float(r)) / fx).normalized();
      float t = 1e9f;
      const float lo[3] = {-5.0f, -4.0f, 0.0f}, hi[3] = {5.0f, 4.0f, 3.0f};
      for (int k = 0; k < 3; ++k) {
        if (d[k] > 1e-6f) t = std::min(t, (hi[k] - scan.origin[k]) / d[k]);
        if (d[k] < -1e-6f) t = std::min(t, (lo[k] - scan.origin[k]) / d[k]);
      }
      scan.points.push_back(scan.origin + t * d);
    }
  }
  return scan;
}

}  // namespace rangemap::test
