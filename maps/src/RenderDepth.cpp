#include <rangemap/maps/RenderDepth.h>

#include "VoxelMapLayout.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

namespace rangemap {
namespace {

/// [t_in, t_out] of the ray o + t·d inside the box [lo, hi] (t ≥ 0); empty when t_in > t_out.
std::pair<double, double> slab(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double t_in = 0, t_out = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0) {
      if (o[i] < lo[i] || o[i] > hi[i]) return {1, 0};
      continue;
    }
    double a = (lo[i] - o[i]) / d[i], b = (hi[i] - o[i]) / d[i];
    if (a > b) std::swap(a, b);
    t_in = std::max(t_in, a), t_out = std::min(t_out, b);
  }
  return {t_in, t_out};
}

/// The blocks that hold an occupied voxel, by packed block index: a ray crosses every other
/// block in one jump.
using OccupiedBlocks = std::unordered_map<std::uint64_t, const VoxelMap::Block*>;

std::uint64_t packBlock(const VoxelIndex& b) {
  constexpr std::uint64_t kMask = (1u << 21) - 1;  // block indices lie within ±2^17
  return (std::uint64_t(b.x()) & kMask) << 42 | (std::uint64_t(b.y()) & kMask) << 21 | (std::uint64_t(b.z()) & kMask);
}

OccupiedBlocks occupiedBlocksOf(const VoxelMap& map) {
  OccupiedBlocks blocks;
  map.forEachBlock([&](const VoxelIndex& first, const VoxelMap::Block& block) {
    for (const Voxel& v : block.voxels) {
      if (map.isOccupied(v)) {
        blocks.emplace(packBlock(first / VoxelMap::kBlockSize), &block);
        return;
      }
    }
  });
  return blocks;
}

/// The integer voxel walk of one ray (Amanatides & Woo): the current voxel, the parametric
/// distance of the next border per axis and between borders.
struct RayWalk {
  VoxelIndex v;
  int step[3];
  double t_max[3], t_delta[3];

  int nextAxis() const { return t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2); }
  /// One voxel on; returns the distance where the new voxel is entered.
  double stepOnce() {
    const int a = nextAxis();
    const double t = t_max[a];
    t_max[a] += t_delta[a];
    v[a] += step[a];
    return t;
  }
  /// Every step up to leaving block b (whose voxels hold nothing occupied) at once; returns the
  /// distance where the voxel beyond it is entered. Equal to stepping one voxel at a time except
  /// where two borders are crossed at the same distance.
  double leaveBlock(const VoxelIndex& b) {
    int n[3];
    double exit_t[3];
    for (int i = 0; i < 3; ++i) {
      const int border = step[i] > 0 ? (b[i] + 1) * VoxelMap::kBlockSize : b[i] * VoxelMap::kBlockSize - 1;
      n[i] = step[i] ? std::abs(border - v[i]) : 0;
      exit_t[i] = step[i] ? t_max[i] + (n[i] - 1) * t_delta[i] : std::numeric_limits<double>::infinity();
    }
    const int a = exit_t[0] < exit_t[1] ? (exit_t[0] < exit_t[2] ? 0 : 2) : (exit_t[1] < exit_t[2] ? 1 : 2);
    const double t = exit_t[a];
    for (int i = 0; i < 3; ++i) {
      const int k = i == a ? n[i] : (step[i] ? std::clamp(int(std::ceil((t - t_max[i]) / t_delta[i])), 0, n[i] - 1) : 0);
      v[i] += step[i] * k;
      t_max[i] += k * t_delta[i];
    }
    return t;
  }
};

RayWalk startWalk(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t, double res, const KeyBox& known) {
  RayWalk w;
  const Eigen::Vector3d start = o + d * t;
  for (int i = 0; i < 3; ++i) {
    w.v[i] = std::clamp(floorToInt(start[i] / res), known.lo[i], known.hi[i]);
    w.step[i] = d[i] > 0 ? 1 : (d[i] < 0 ? -1 : 0);
    w.t_delta[i] = w.step[i] ? res / std::abs(d[i]) : std::numeric_limits<double>::infinity();
    w.t_max[i] = w.step[i] ? ((w.v[i] + (w.step[i] > 0)) * res - o[i]) / d[i] : std::numeric_limits<double>::infinity();
  }
  return w;
}

/// Walks one ray o + t·d (d's sensor-frame +X component is 1, so t is the depth) through the
/// known box up to t_end and returns the depth where it enters the first occupied voxel, or 0.
float firstOccupiedDepth(const VoxelMap& map, const OccupiedBlocks& occupied, const KeyBox& known, const Eigen::Vector3d& o,
                         const Eigen::Vector3d& d, double t_end) {
  const double res = map.resolution();
  const Eigen::Vector3d lo = known.lo.cast<double>() * res, hi = (known.hi.cast<double>().array() + 1) * res;
  auto [t, t_out] = slab(o, d, lo, hi);
  t_out = std::min(t_out, t_end);
  if (t > t_out) return 0;
  RayWalk w = startWalk(o, d, t, res, known);
  while (t <= t_out) {
    const VoxelIndex b(w.v.x() >> VoxelMap::kBlockBits, w.v.y() >> VoxelMap::kBlockBits, w.v.z() >> VoxelMap::kBlockBits);
    const auto it = occupied.find(packBlock(b));
    if (it == occupied.end()) {
      t = w.leaveBlock(b);
    } else {
      do {  // inside a block with occupied voxels: voxel by voxel
        if (map.isOccupied(it->second->voxels[static_cast<std::size_t>(detail::localOffset(w.v))])) return static_cast<float>(t);
        t = w.stepOnce();
      } while (t <= t_out && VoxelIndex(w.v.x() >> VoxelMap::kBlockBits, w.v.y() >> VoxelMap::kBlockBits, w.v.z() >> VoxelMap::kBlockBits) == b);
    }
    if (!known.contains(w.v)) return 0;
  }
  return 0;
}

/// The sensor-frame ray of pixel (r, c) with +X component 1 (so that its parameter is depth).
Eigen::Vector3d pixelRay(const TCamera& cam, int r, int c) {
  Eigen::Vector2d n((c - cam.cx) / cam.fx, (r - cam.cy) / cam.fy);
  if (cam.hasDistortion()) n = undistortPlumbBob(cam, n.x(), n.y());
  return {1.0, -n.x(), -n.y()};
}

}  // namespace

DepthImage renderDepth(const VoxelMap& map, const TCamera& camera, const Pose3D& T_map_sensor, double max_range_m, int threads) {
  if (!camera.isValid() || camera.ncols == 0 || camera.nrows == 0) {
    throw std::invalid_argument("renderDepth: the camera cannot project (zero or non-finite intrinsics, or no pixels)");
  }
  DepthImage depth = DepthImage::Zero(camera.nrows, camera.ncols);
  const KeyBox known = map.knownBox();
  if (known.empty()) return depth;
  const OccupiedBlocks occupied = occupiedBlocksOf(map);
  const Eigen::Vector3d o = T_map_sensor.translation();
  const Eigen::Matrix3d& R = T_map_sensor.rotation();
  auto rows = [&](const tbb::blocked_range<int>& range) {
    for (int r = range.begin(); r != range.end(); ++r) {
      for (int c = 0; c < int(camera.ncols); ++c) {
        const Eigen::Vector3d ray = pixelRay(camera, r, c);
        const double t_end = max_range_m > 0 ? max_range_m / ray.norm() : std::numeric_limits<double>::infinity();
        depth(r, c) = firstOccupiedDepth(map, occupied, known, o, R * ray, t_end);
      }
    }
  };
  tbb::task_arena arena(threads > 0 ? threads : tbb::this_task_arena::max_concurrency());
  arena.execute([&] { tbb::parallel_for(tbb::blocked_range<int>(0, int(camera.nrows), 8), rows); });
  return depth;
}

}  // namespace rangemap
