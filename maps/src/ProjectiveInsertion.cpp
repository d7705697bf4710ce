#include <rangemap/maps/VoxelMap.h>

#include "ThreadArena.h"
#include "VoxelUpdateSet.h"

#include <tbb/blocked_range.h>

#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

// VoxelMap's projective (voxel-centric) insertion of an organised depth image.

namespace rangemap {
namespace {

/// The pixel whose square [i − ½, i + ½) holds image coordinate u; −1 off to the left or far out.
inline int nearestPixel(double u) {
  const double v = u + 0.5;
  if (!(v > -1.0 && v < 1e9)) return -1;
  return floorToInt(v);
}

/// The camera's view frustum in the sensor frame (+X forward, image left = +Y, up = +Z) as
/// half-spaces a·p + b ≥ 0: in front, within `reach` along X, and inside the image's four
/// edges (pixel squares included).
struct FrustumPlanes {
  std::array<Eigen::Vector3d, 6> a;
  std::array<double, 6> b;

  /// The z indices in [lo, hi] whose points p0 + z·step lie in all half-spaces, widened by one
  /// voxel on each side for rounding (the caller tests each voxel exactly). Empty: z0 > z1.
  std::pair<int, int> interval(const Eigen::Vector3d& p0, const Eigen::Vector3d& step, int lo, int hi) const {
    double z0 = lo, z1 = hi;
    for (std::size_t k = 0; k < a.size(); ++k) {
      const double g0 = a[k].dot(p0) + b[k], slope = a[k].dot(step);
      if (slope > 0) {
        z0 = std::max(z0, std::ceil(-g0 / slope) - 1);
      } else if (slope < 0) {
        z1 = std::min(z1, std::floor(-g0 / slope) + 1);
      } else if (g0 < 0) {
        return {1, 0};
      }
    }
    if (!(z0 <= z1)) return {1, 0};
    return {int(z0), int(z1)};
  }
};

FrustumPlanes frustumPlanes(const DepthImageView& image, double reach) {
  const double W = double(image.cols), H = double(image.rows);
  FrustumPlanes f;
  f.a = {Eigen::Vector3d(1, 0, 0),
         Eigen::Vector3d(-1, 0, 0),
         Eigen::Vector3d(image.cx + 0.5, -image.fx, 0),     // column ≥ −½
         Eigen::Vector3d(W - 0.5 - image.cx, image.fx, 0),  // column < W − ½
         Eigen::Vector3d(image.cy + 0.5, 0, -image.fy),     // row ≥ −½
         Eigen::Vector3d(H - 0.5 - image.cy, 0, image.fy)}; // row < H − ½
  f.b = {0, reach, 0, 0, 0, 0};
  return f;
}

void checkView(const DepthImageView& image) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("VoxelMap::insertDepthImage: " + what); };
  if (!image.depth_m || image.rows <= 0 || image.cols <= 0) fail("the depth image has no pixels");
  if (image.rows > 65535 || image.cols > 65535) fail("the depth image exceeds 65535 pixels a side");
  const bool finite = std::isfinite(image.fx) && std::isfinite(image.fy) && std::isfinite(image.cx) && std::isfinite(image.cy);
  if (!finite || image.fx == 0 || image.fy == 0) {
    fail("intrinsics cannot project: fx=" + std::to_string(image.fx) + " fy=" + std::to_string(image.fy) +
         " (fx and fy must be non-zero, every parameter finite)");
  }
}

/// The number of valid depths and the largest. On the bit patterns, so that it vectorises (a
/// float max reduction does not without fast-math): a depth is valid when positive and finite,
/// i.e. 0 < bits < those of +inf, and such floats order as their bits do.
std::pair<std::size_t, float> validDepths(const DepthImageView& image) {
  std::int32_t max_bits = 0;
  std::size_t valid = 0;
  const std::size_t n = image.size();
  for (std::size_t i = 0; i < n; ++i) {
    std::int32_t bits;
    std::memcpy(&bits, image.depth_m + i, sizeof bits);
    const bool ok = (bits > 0) & (bits < 0x7f800000);
    max_bits = std::max(max_bits, ok ? bits : 0);
    valid += ok;
  }
  float max_depth;
  std::memcpy(&max_depth, &max_bits, sizeof max_depth);
  return {valid, max_depth};
}

/// The map-frame box of the frustum: the sensor and the four image corners at `reach` (in range
/// mode every point is nearer along +X than its range, so the same box encloses it).
KeyBox frustumBox(const DepthImageView& image, double reach, double inv_resolution, bool& addressable) {
  const double W = double(image.cols), H = double(image.rows);
  Eigen::Vector3d lo = image.T_map_sensor.translation(), hi = lo;
  for (const auto& [c, r] : {std::pair{-0.5, -0.5}, {W - 0.5, -0.5}, {-0.5, H - 0.5}, {W - 0.5, H - 0.5}}) {
    const Eigen::Vector3d p =
        image.T_map_sensor.composePoint(reach * Eigen::Vector3d(1, (image.cx - c) / image.fx, (image.cy - r) / image.fy));
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  KeyBox box;
  addressable = voxelIndexOf(lo, inv_resolution, box.lo) && voxelIndexOf(hi, inv_resolution, box.hi);
  return box;
}

}  // namespace

bool VoxelMap::insertDepthImage(const DepthImageView& image, InsertStats* stats_out) {
  checkView(image);
  InsertStats stats;
  const OccupancyOptions& o = options_.occupancy;
  if (o.sensor_model == SensorModel::range_uncertainty && !(std::isfinite(image.sigma_m) && image.sigma_m >= 0)) {
    throw std::invalid_argument("VoxelMap::insertDepthImage: sigma_m is " + std::to_string(image.sigma_m) +
                                " (the range sensor model needs a finite number >= 0)");
  }
  const auto [valid, max_depth] = validDepths(image);
  stats.points = valid;
  if (max_depth == 0) return false;
  const double margin = std::max(0.5 * std::sqrt(3.0) * o.resolution,
                                 o.sensor_model == SensorModel::range_uncertainty ? o.sigma_extent * image.sigma_m : 0.0);
  double reach = max_depth + margin;
  if (o.max_range_m > 0) reach = std::min(reach, o.max_range_m);
  bool addressable = false;
  const KeyBox box = frustumBox(image, reach, inv_resolution_, addressable);
  if (!addressable) {
    stats.out_of_bounds = stats.points;
    if (stats_out) *stats_out += stats;
    return false;
  }
  detail::VoxelUpdateSet updates(box.lo, box.hi);
  markFrustum(image, box, reach, margin, updates);
  updates.finish();
  applyUpdates(updates, [&](const VoxelIndex&) { return hit_; });
  stats.free_updates = updates.freeCount();
  stats.occupied_updates = updates.occupiedCount();
  if (stats_out) *stats_out += stats;
  return stats.free_updates + stats.occupied_updates > 0;
}

void VoxelMap::markFrustum(const DepthImageView& image, const KeyBox& box, double reach, double margin,
                           detail::VoxelUpdateSet& updates) const {
  const double max_range = options_.occupancy.max_range_m;
  const Pose3D T_sensor_map = image.T_map_sensor.inverse();
  const Eigen::Matrix3d R = T_sensor_map.rotation();
  const Eigen::Vector3d t = T_sensor_map.translation();
  const FrustumPlanes frustum = frustumPlanes(image, reach);
  // Along a column of voxels (x, y fixed) the sensor-frame centre moves linearly with z, so
  // the frustum cuts out one interval of z: only those voxels are projected.
  const Eigen::Vector3d step = R.col(2) * resolution();
  const int nx = box.hi.x() - box.lo.x() + 1;
  detail::parallelFor(options_.threads, std::size_t(nx), 1, [&](const tbb::blocked_range<std::size_t>& xs) {
    for (std::size_t xi = xs.begin(); xi != xs.end(); ++xi) {
      const int x = box.lo.x() + int(xi);
      for (int y = box.lo.y(); y <= box.hi.y(); ++y) {
        const Eigen::Vector3d p0 = R * centreOf(VoxelIndex(x, y, 0)) + t;
        const auto [z0, z1] = frustum.interval(p0, step, box.lo.z(), box.hi.z());
        for (int z = z0; z <= z1; ++z) {
          const Eigen::Vector3d p = p0 + double(z) * step;
          if (p.x() <= 0) continue;
          const double inv_x = 1.0 / p.x();
          const int c = nearestPixel(image.cx - image.fx * p.y() * inv_x);
          const int r = nearestPixel(image.cy - image.fy * p.z() * inv_x);
          if (c < 0 || r < 0 || c >= image.cols || r >= image.rows) continue;
          const float D = image.at(r, c);
          if (!(D > 0 && std::isfinite(D))) continue;
          const double zv = image.range_is_depth ? p.x() : p.norm();
          if (max_range > 0 && zv > max_range) continue;
          if (zv < D - margin) {
            updates.markFree(VoxelIndex(x, y, z));
          } else if (zv <= D + margin && (max_range <= 0 || D <= max_range)) {
            updates.markOccupied(VoxelIndex(x, y, z));
          }
        }
      }
    }
  });
}

}  // namespace rangemap
