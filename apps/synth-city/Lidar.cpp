#include "Lidar.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace rangemap::synth {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kAzimuthBins = 720;

struct Ray {
  Eigen::Vector3d o, d;
};

double hitBox(const Ray& r, const Box& b) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(r.d[k]) < 1e-12) {
      if (r.o[k] < b.lo[k] || r.o[k] > b.hi[k]) return -1;
      continue;
    }
    double a = (b.lo[k] - r.o[k]) / r.d[k], c = (b.hi[k] - r.o[k]) / r.d[k];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a), t1 = std::min(t1, c);
    if (t0 > t1) return -1;
  }
  return t0 > 0 ? t0 : -1;
}

/// The nearest positive root of |o + t·d − c|² = r² over the axes in `mask`.
double hitQuadric(const Ray& r, const Eigen::Vector3d& c, double radius, const Eigen::Vector3d& mask) {
  const Eigen::Vector3d oc = (r.o - c).cwiseProduct(mask), d = r.d.cwiseProduct(mask);
  const double a = d.squaredNorm(), b = oc.dot(d), q = oc.squaredNorm() - radius * radius;
  const double disc = b * b - a * q;
  if (a < 1e-12 || disc < 0) return -1;
  const double s = std::sqrt(disc), t = (-b - s) / a;
  return t > 0 ? t : -1;  // from inside (q < 0) the ray sees no surface of this one
}

double hitTree(const Ray& r, const Tree& tree, Material& what) {
  double best = -1;
  const double trunk = hitQuadric(r, Eigen::Vector3d(tree.at.x(), tree.at.y(), 0), tree.trunk_radius, Eigen::Vector3d(1, 1, 0));
  if (trunk > 0) {
    const double z = r.o.z() + trunk * r.d.z();
    if (z >= 0 && z <= tree.trunk_height) best = trunk;
  }
  const double crown = hitQuadric(r, Eigen::Vector3d(tree.at.x(), tree.at.y(), tree.crown_z), tree.crown_radius, Eigen::Vector3d(1, 1, 1));
  if (crown > 0 && (best < 0 || crown < best)) best = crown;
  if (best > 0) what = Material::tree;
  return best;
}

float reflectanceOf(Material m) {
  switch (m) {
    case Material::ground: return 0.12f;
    case Material::building: return 0.35f;
    case Material::tree: return 0.55f;
    case Material::car: return 0.85f;
  }
  return 0.0f;
}

/// The objects within reach of the sensor, by the azimuth bins they may be seen in: a ray tests
/// only its bin's.
struct NearbyObjects {
  std::array<std::vector<int>, kAzimuthBins> boxes, trees;

  NearbyObjects(const City& city, const Eigen::Vector2d& at, double reach) {
    auto place = [&](std::array<std::vector<int>, kAzimuthBins>& bins, int index, const Eigen::Vector2d& centre, double radius) {
      const Eigen::Vector2d v = centre - at;
      const double d = v.norm();
      if (d - radius > reach) return;
      if (d <= radius + 0.5) {
        for (auto& bin : bins) bin.push_back(index);
        return;
      }
      const double mid = std::atan2(v.y(), v.x()), half = std::asin(std::min(1.0, radius / d)) + 2 * kPi / kAzimuthBins;
      const int first = int(std::floor((mid - half) / (2 * kPi) * kAzimuthBins)), last = int(std::floor((mid + half) / (2 * kPi) * kAzimuthBins));
      for (int b = first; b <= last; ++b) bins[std::size_t(((b % kAzimuthBins) + kAzimuthBins) % kAzimuthBins)].push_back(index);
    };
    for (int i = 0; i < int(city.boxes.size()); ++i) {
      const Box& b = city.boxes[std::size_t(i)];
      const Eigen::Vector2d lo = b.lo.head<2>(), hi = b.hi.head<2>();
      place(boxes, i, (lo + hi) / 2, (hi - lo).norm() / 2);
    }
    for (int i = 0; i < int(city.trees.size()); ++i) {
      const Tree& t = city.trees[std::size_t(i)];
      place(trees, i, t.at, std::max(t.trunk_radius, t.crown_radius));
    }
  }
};

/// A hash of (seed, scan position, ray) to [−1, 1): the same noise for the same ray, everywhere.
double noiseOf(std::uint64_t seed, const CarPose& p, int ray) {
  Random r(seed ^ (std::uint64_t(std::llround(p.x * 1000)) * 0x9e3779b97f4a7c15ull) ^ (std::uint64_t(std::llround(p.y * 1000)) << 21) ^
           (std::uint64_t(ray) << 40));
  return r.uniform(-1.0, 1.0);
}

}  // namespace

std::vector<CarPose> driveStreets(const City& city, int scans, double speed, double rate, double lane, std::uint64_t seed) {
  Random rng(seed * 7919 + 17);
  const double p = city.options.pitch();
  const std::array<Eigen::Vector2i, 4> dirs = {Eigen::Vector2i(1, 0), Eigen::Vector2i(0, 1), Eigen::Vector2i(-1, 0), Eigen::Vector2i(0, -1)};
  Eigen::Vector2i node(city.options.blocks_x / 2, city.options.blocks_y / 2);
  int heading = 0;
  auto inside = [&](const Eigen::Vector2i& n) { return n.x() >= 0 && n.y() >= 0 && n.x() <= city.options.blocks_x && n.y() <= city.options.blocks_y; };
  auto turn = [&] {  // at a crossing: on 50 %, left 25 %, right 25 %, whichever stays on the grid
    for (int attempt = 0; attempt < 16; ++attempt) {
      const int r = rng.below(4), h = (heading + (r < 2 ? 0 : r == 2 ? 1 : 3)) % 4;
      if (inside(node + dirs[std::size_t(h)])) return heading = h;
    }
    return heading = (heading + 2) % 4;  // a dead end: back
  };
  if (!inside(node + dirs[0])) turn();
  std::vector<CarPose> out;
  double s = 0.0;  // along the street from `node`
  const double step = speed / rate;
  for (int i = 0; i < scans; ++i) {
    const Eigen::Vector2d d = dirs[std::size_t(heading)].cast<double>();
    const Eigen::Vector2d at = node.cast<double>() * p + d * s + Eigen::Vector2d(d.y(), -d.x()) * lane;
    out.push_back({at.x(), at.y(), std::atan2(d.y(), d.x())});
    s += step;
    while (s >= p) {
      s -= p;
      node += dirs[std::size_t(heading)];
      turn();
    }
  }
  return out;
}

std::vector<float> scanCity(const City& city, const CarPose& pose, const LidarOptions& lidar, std::uint64_t seed) {
  const Eigen::Vector3d origin(pose.x, pose.y, lidar.height);
  const NearbyObjects near(city, origin.head<2>(), lidar.max_range);
  std::vector<float> out;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  for (int beam = 0; beam < lidar.beams; ++beam) {
    const double el = (lidar.top_deg + (lidar.bottom_deg - lidar.top_deg) * beam / std::max(1, lidar.beams - 1)) * kPi / 180;
    for (int k = 0; k < lidar.azimuth_steps; ++k) {
      const double az = 2 * kPi * k / lidar.azimuth_steps;
      const Eigen::Vector3d local(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const Ray ray{origin, Eigen::Vector3d(c * local.x() - s * local.y(), s * local.x() + c * local.y(), local.z())};
      double best = ray.d.z() < -1e-9 ? -origin.z() / ray.d.z() : -1;
      Material what = Material::ground;
      const double world_az = std::atan2(ray.d.y(), ray.d.x());
      const auto bin = std::size_t(((int(std::floor(world_az / (2 * kPi) * kAzimuthBins)) % kAzimuthBins) + kAzimuthBins) % kAzimuthBins);
      for (int i : near.boxes[bin]) {
        const double t = hitBox(ray, city.boxes[std::size_t(i)]);
        if (t > 0 && (best < 0 || t < best)) best = t, what = city.boxes[std::size_t(i)].material;
      }
      for (int i : near.trees[bin]) {
        Material m = what;
        const double t = hitTree(ray, city.trees[std::size_t(i)], m);
        if (t > 0 && (best < 0 || t < best)) best = t, what = m;
      }
      if (best < 0 || best > lidar.max_range) continue;
      const double range = best + lidar.noise * noiseOf(seed, pose, beam * lidar.azimuth_steps + k);
      const Eigen::Vector3f p = (local * range).cast<float>();
      out.insert(out.end(), {p.x(), p.y(), p.z(), reflectanceOf(what)});
    }
  }
  return out;
}

}  // namespace rangemap::synth
