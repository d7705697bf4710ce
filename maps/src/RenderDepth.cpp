#include <rangemap/maps/RenderDepth.h>

#include "VoxelMapLayout.h"

#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <array>
#include <bit>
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
    for (int i = 0; i < VoxelMap::kBlockVoxels; ++i) {
      if (map.isOccupied(block, i)) {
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
  /// Every step up to leaving the cube of `size` voxels from `lo` (which holds nothing
  /// occupied) at once; returns the distance where the voxel beyond it is entered. Equal to
  /// stepping one voxel at a time except where two borders are crossed at the same distance.
  double leaveCube(const VoxelIndex& lo, int size) {
    int n[3];
    double exit_t[3];
    for (int i = 0; i < 3; ++i) {
      const int border = step[i] > 0 ? lo[i] + size : lo[i] - 1;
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
      t = w.leaveCube(b * VoxelMap::kBlockSize, VoxelMap::kBlockSize);
    } else {
      do {  // inside a block with occupied voxels: voxel by voxel
        if (map.isOccupied(*it->second, detail::localOffset(w.v))) return static_cast<float>(t);
        t = w.stepOnce();
      } while (t <= t_out && VoxelIndex(w.v.x() >> VoxelMap::kBlockBits, w.v.y() >> VoxelMap::kBlockBits, w.v.z() >> VoxelMap::kBlockBits) == b);
    }
    if (!known.contains(w.v)) return 0;
  }
  return 0;
}

/// The cube of the octree that holds a voxel and is all one thing: a leaf (occupied or not) or
/// a subtree that does not exist (unknown).
struct OctreeCell {
  bool occupied;
  VoxelIndex lo;  // its first voxel, in map voxel indices (OctoMap key − 2^15)
  int size;       // its edge in voxels
};

constexpr int kKeyOffset = 1 << 15;  // OctoMap's tree_max_val: the key of voxel index 0

/// Finds the cell holding each voxel of one walk. A walk moves to a neighbouring cell, which
/// shares all but the lowest levels of its path from the root with the last one: the path is
/// kept, and each lookup descends only from the deepest node that still holds the new voxel.
template <class Tree>
class OctreeCellFinder {
 public:
  using Node = typename Tree::NodeType;

  explicit OctreeCellFinder(const Tree& tree) : tree_(tree), depth_max_(int(tree.getTreeDepth())) {
    path_[0] = tree.getRoot();
  }

  OctreeCell cellHolding(const VoxelIndex& v) {
    const octomap::OcTreeKey key(static_cast<octomap::key_type>(v.x() + kKeyOffset), static_cast<octomap::key_type>(v.y() + kKeyOffset),
                                 static_cast<octomap::key_type>(v.z() + kKeyOffset));
    // The nodes of the path above the highest key bit that changed hold the new voxel too.
    const unsigned changed = unsigned(key[0] ^ last_key_[0]) | unsigned(key[1] ^ last_key_[1]) | unsigned(key[2] ^ last_key_[2]);
    const int shared_depth = changed == 0 ? depth_max_ : depth_max_ - std::bit_width(changed);
    int depth = std::min(path_depth_, std::max(shared_depth, 0));
    last_key_ = key;
    const Node* node = path_[depth];
    if (!node) return cell(key, 0, false);
    while (depth < depth_max_ && tree_.nodeHasChildren(node)) {
      const unsigned child = octomap::computeChildIdx(key, depth_max_ - 1 - depth);
      if (!tree_.nodeChildExists(node, child)) {
        path_depth_ = depth;
        return cell(key, depth + 1, false);
      }
      node = tree_.getNodeChild(node, child);
      path_[++depth] = node;
    }
    path_depth_ = depth;
    return cell(key, depth, tree_.isNodeOccupied(node));
  }

 private:
  OctreeCell cell(const octomap::OcTreeKey& key, int depth, bool occupied) const {
    const int bits = depth_max_ - depth;
    VoxelIndex lo;
    for (int i = 0; i < 3; ++i) lo[i] = ((int(key[unsigned(i)]) >> bits) << bits) - kKeyOffset;
    return OctreeCell{occupied, lo, 1 << bits};
  }

  const Tree& tree_;
  int depth_max_;
  std::array<const Node*, 17> path_{};  // path_[k]: the node at depth k holding the last voxel
  int path_depth_ = 0;                  // path_[0 .. path_depth_] are valid
  octomap::OcTreeKey last_key_{0, 0, 0};
};

/// As firstOccupiedDepth, through an octree's cells: every leaf that is not occupied and every
/// missing subtree is crossed in one jump, within OctoMap's key range.
template <class Tree>
float firstOccupiedDepthInTree(const Tree& tree, double res, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_end) {
  const KeyBox keys{VoxelIndex::Constant(-kKeyOffset), VoxelIndex::Constant(kKeyOffset - 1)};
  auto [t, t_out] = slab(o, d, Eigen::Vector3d::Constant(-kKeyOffset * res), Eigen::Vector3d::Constant(kKeyOffset * res));
  t_out = std::min(t_out, t_end);
  if (t > t_out) return 0;
  RayWalk w = startWalk(o, d, t, res, keys);
  OctreeCellFinder<Tree> cells(tree);
  while (t <= t_out) {
    const OctreeCell cell = cells.cellHolding(w.v);
    if (cell.occupied) return static_cast<float>(t);
    t = cell.size == 1 ? w.stepOnce() : w.leaveCube(cell.lo, cell.size);
    if (!keys.contains(w.v)) return 0;
  }
  return 0;
}

/// The sensor-frame ray of pixel (r, c) with +X component 1 (so that its parameter is depth).
Eigen::Vector3d pixelRay(const TCamera& cam, int r, int c) {
  Eigen::Vector2d n((c - cam.cx) / cam.fx, (r - cam.cy) / cam.fy);
  if (cam.hasDistortion()) n = undistortPlumbBob(cam, n.x(), n.y());
  return {1.0, -n.x(), -n.y()};
}

/// Fills the image row by row on `threads` threads: depth(r, c) = firstDepth(o, d, t_end) for
/// each pixel's map-frame ray d (+X component 1 in the sensor frame).
template <class FirstDepth>
DepthImage renderRows(const TCamera& camera, const Pose3D& T_map_sensor, double max_range_m, int threads, FirstDepth&& firstDepth) {
  DepthImage depth = DepthImage::Zero(camera.nrows, camera.ncols);
  const Eigen::Vector3d o = T_map_sensor.translation();
  const Eigen::Matrix3d& R = T_map_sensor.rotation();
  auto rows = [&](const tbb::blocked_range<int>& range) {
    for (int r = range.begin(); r != range.end(); ++r) {
      for (int c = 0; c < int(camera.ncols); ++c) {
        const Eigen::Vector3d ray = pixelRay(camera, r, c);
        const double t_end = max_range_m > 0 ? max_range_m / ray.norm() : std::numeric_limits<double>::infinity();
        depth(r, c) = firstDepth(o, Eigen::Vector3d(R * ray), t_end);
      }
    }
  };
  tbb::task_arena arena(threads > 0 ? threads : tbb::this_task_arena::max_concurrency());
  arena.execute([&] { tbb::parallel_for(tbb::blocked_range<int>(0, int(camera.nrows), 8), rows); });
  return depth;
}

void checkCamera(const TCamera& camera) {
  if (!camera.isValid() || camera.ncols == 0 || camera.nrows == 0) {
    throw std::invalid_argument("renderDepth: the camera cannot project (zero or non-finite intrinsics, or no pixels)");
  }
}

template <class Tree>
DepthImage renderTree(const Tree& tree, double res, const TCamera& camera, const Pose3D& T_map_sensor, double max_range_m, int threads) {
  checkCamera(camera);
  return renderRows(camera, T_map_sensor, max_range_m, threads, [&](const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_end) {
    return firstOccupiedDepthInTree(tree, res, o, d, t_end);
  });
}

}  // namespace

DepthImage renderDepth(const VoxelMap& map, const TCamera& camera, const Pose3D& T_map_sensor, double max_range_m, int threads) {
  checkCamera(camera);
  const KeyBox known = map.knownBox();
  if (known.empty()) return DepthImage::Zero(camera.nrows, camera.ncols);
  const OccupiedBlocks occupied = occupiedBlocksOf(map);
  return renderRows(camera, T_map_sensor, max_range_m, threads, [&](const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_end) {
    return firstOccupiedDepth(map, occupied, known, o, d, t_end);
  });
}

DepthImage renderDepth(const OccupancyOctree& map, const TCamera& camera, const Pose3D& T_map_sensor, double max_range_m, int threads) {
  return renderTree(map.octree(), map.resolution(), camera, T_map_sensor, max_range_m, threads);
}

DepthImage renderDepth(const ColourOctree& map, const TCamera& camera, const Pose3D& T_map_sensor, double max_range_m, int threads) {
  return renderTree(map.octree(), map.resolution(), camera, T_map_sensor, max_range_m, threads);
}

}  // namespace rangemap
