#include "RayKernels.h"
#include "RayKernelsAvx512.h"

#include <rangemap/core/KernelLevel.h>

#include <limits>

namespace rangemap::detail {
namespace {

#ifdef RANGEMAP_HAVE_AVX512_RAYS
bool vectorWalkers() { return kernelsMayUse(KernelLevel::avx512); }
#endif

/// BoxMarker for walks: a walk crosses several voxels of a block in a row, so the block's words
/// (and whether it lies in the box, which holds whole blocks) are looked up once per block, and
/// bits bound for one word are gathered and set with one atomic OR (a full barrier on x86)
/// when the walk leaves that word, not one per voxel.
class WalkMarker {
 public:
  explicit WalkMarker(const BoxMarker& mark) : mark_(mark) {}
  WalkMarker(const WalkMarker&) = delete;
  WalkMarker& operator=(const WalkMarker&) = delete;
  ~WalkMarker() { flush(); }

  void operator()(const VoxelIndex& v) {
    const Eigen::Vector3i block = BlockBitSet::blockOfVoxel(v);
    if (block != block_) {
      block_ = block;
      words_ = mark_.free && mark_.free->contains(v) ? mark_.free->wordsFor(v) : nullptr;
    }
    if (!words_) return mark_.outside(v);
    std::uint64_t* word = BlockBitSet::wordOf(words_, v);
    if (word != word_) {
      flush();
      word_ = word;
    }
    pending_ |= BlockBitSet::bitOf(v);
  }

  void flush() {
    if (word_) BlockBitSet::orBits(word_, pending_);
    word_ = nullptr;
    pending_ = 0;
  }

 private:
  const BoxMarker& mark_;
  Eigen::Vector3i block_{std::numeric_limits<int>::min(), 0, 0};  // no block's coordinates
  std::uint64_t* words_ = nullptr;
  std::uint64_t* word_ = nullptr;  // the word pending_'s bits go to
  std::uint64_t pending_ = 0;
};

void markRayKeysScalar(const OctoMapKeying::RayWalk* walks, std::size_t n, const BoxMarker& mark) {
  WalkMarker marker(mark);
  for (std::size_t i = 0; i < n; ++i) {
    OctoMapKeying::RayWalk w = walks[i];
    if (w.current == w.end) continue;
    do {
      marker(voxelIndexOfKey(w.current));
    } while (OctoMapKeying::nextRayKey(w));
  }
}

/// stepVoxelWalk's walk, step for step, with its state in scalars: indexing the walk's arrays
/// by the chosen axis kept them in memory, and each step waited on the store of the one before.
void walkInRegisters(const VoxelWalk& walk, WalkMarker& marker) {
  int x = walk.current.x(), y = walk.current.y(), z = walk.current.z();
  const int ex = walk.end.x(), ey = walk.end.y(), ez = walk.end.z();
  double tx = walk.t_max[0], ty = walk.t_max[1], tz = walk.t_max[2];
  marker(VoxelIndex(x, y, z));
  for (int steps = walk.steps; steps > 0; --steps) {
    const int axis = nextWalkAxis(tx, ty, tz, x == ex, y == ey, z == ez);
    if (axis == 0) {
      x += walk.step[0], tx += walk.t_delta[0];
    } else if (axis == 1) {
      y += walk.step[1], ty += walk.t_delta[1];
    } else {
      z += walk.step[2], tz += walk.t_delta[2];
    }
    marker(VoxelIndex(x, y, z));
  }
}

void markVoxelWalksScalar(const VoxelWalk* walks, std::size_t n, const BoxMarker& mark) {
  WalkMarker marker(mark);
  for (std::size_t i = 0; i < n; ++i) walkInRegisters(walks[i], marker);
}

}  // namespace

PointKeys keysOfPoints(const OctoMapKeying& keying, const Eigen::Vector3f* points, std::size_t n, std::uint64_t* keys) {
#ifdef RANGEMAP_HAVE_AVX512_RAYS
  if (vectorWalkers()) return keysOfPointsAvx512(keying, points, n, keys);
#endif
  PointKeys found;
  std::uint64_t previous = kNoPointKey;
  for (std::size_t i = 0; i < n; ++i) keyOfPointInRun(keying, points[i], previous, keys, found);
  return found;
}

namespace {

/// startRays of ends given as three floats each (point3d and Eigen::Vector3f alike).
RayStarts startRaysOf(const OctoMapKeying& keying, const octomap::point3d& origin, const float* xyz, std::size_t n,
                      OctoMapKeying::RayWalk* walks, bool* traced, std::uint32_t* end_runs) {
#ifdef RANGEMAP_HAVE_AVX512_RAYS
  if (vectorWalkers()) return startRaysAvx512(keying, origin, xyz, n, walks, traced, end_runs);
#endif
  RayStarts found;
  for (std::size_t i = 0; i < n; ++i) startRayOf(keying, origin, xyz, i, walks, traced, end_runs, found);
  return found;
}

}  // namespace

RayStarts startRays(const OctoMapKeying& keying, const octomap::point3d& origin, const octomap::point3d* ends, std::size_t n,
                    OctoMapKeying::RayWalk* walks, bool* traced, std::uint32_t* end_runs) {
  static_assert(sizeof(octomap::point3d) == 3 * sizeof(float));
  return startRaysOf(keying, origin, n ? &ends[0](0) : nullptr, n, walks, traced, end_runs);
}

RayStarts startRays(const OctoMapKeying& keying, const octomap::point3d& origin, const Eigen::Vector3f* ends, std::size_t n,
                    OctoMapKeying::RayWalk* walks, bool* traced, std::uint32_t* end_runs) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float));
  return startRaysOf(keying, origin, n ? ends[0].data() : nullptr, n, walks, traced, end_runs);
}

bool walksInLinearBits(const BlockBitSet& free) {
#ifdef RANGEMAP_HAVE_AVX512_RAYS
  return free.dense() && (free.blockCount() << (3 * BlockBitSet::kBits)) <= LinearBits::kMaxVoxels && vectorWalkers();
#else
  (void)free;
  return false;
#endif
}

void markRayKeys(const OctoMapKeying::RayWalk* walks, std::size_t n, BlockBitSet* free,
                 const std::function<void(const octomap::OcTreeKey&)>& outside, BitSetSharing sharing, LinearBits* linear) {
  const std::function<void(const VoxelIndex&)> to_key = [&](const VoxelIndex& v) {
    outside(keyOfVoxelIndex(v));
  };
  const BoxMarker mark{free, to_key};
#ifdef RANGEMAP_HAVE_AVX512_RAYS
  // 32-bit bit numbers: boxes up to 2^32 voxels.
  if (free && (free->dense() || free->blockCount() <= kMaxLaneBlocks) && vectorWalkers()) {
    return markRayKeysAvx512(walks, n, mark, sharing, linear);
  }
#else
  (void)sharing;
  (void)linear;
#endif
  markRayKeysScalar(walks, n, mark);
}

void markVoxelWalks(const VoxelWalk* walks, std::size_t n, BlockBitSet* free,
                    const std::function<void(const VoxelIndex&)>& outside, BitSetSharing sharing) {
  const BoxMarker mark{free, outside};
#ifdef RANGEMAP_HAVE_AVX512_RAYS
  if (free && (free->dense() || free->blockCount() <= kMaxLaneBlocks) && vectorWalkers()) {
    return markVoxelWalksAvx512(walks, n, mark, sharing);
  }
#else
  (void)sharing;
#endif
  markVoxelWalksScalar(walks, n, mark);
}

}  // namespace rangemap::detail
