#pragma once

#include "BlockBitSet.h"
#include "LinearBits.h"
#include "PackedVoxelIndex.h"

#include <rangemap/maps/OctoMapRays.h>
#include <rangemap/core/KeyBox.h>
#include <rangemap/core/VoxelIndex.h>
#include <rangemap/maps/VoxelWalk.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <functional>

namespace rangemap::detail {

/// The free-space walkers (OctoMap-exact keys, VoxelMap voxels) run eight rays at a time when
/// the kernel level (rangemap/core/KernelLevel.h) allows AVX-512, one at a time otherwise; tests
/// force the level to check that both give the same voxels.

/// What startRays found besides the walks.
struct RayStarts {
  std::size_t untraced = 0;  // rays not traced (an end outside the key range)
  std::size_t end_runs = 0;  // indices written to end_runs
};

/// OctoMapKeying::startRay(origin, ends[i], walks[i]) for n rays from one origin, with traced[i]
/// its result; eight rays at a time where the CPU has AVX-512, with the same operations in the
/// same precision, so the walks are identical bit for bit. An untraced ray's walk has no step
/// (its end is set to its start). end_runs (room for n) lists, in order, each traced ray whose
/// end key differs from the ray's before (or that is the first): the end keys of the traced
/// rays are those of the listed ones, each run of neighbouring pixels' equal keys listed once.
/// The origin must be inside the key range.
RayStarts startRays(const OctoMapKeying& keying, const octomap::point3d& origin, const octomap::point3d* ends, std::size_t n,
                    OctoMapKeying::RayWalk* walks, bool* traced, std::uint32_t* end_runs);
/// The same for ends held as a scan holds its points, read where they lie.
RayStarts startRays(const OctoMapKeying& keying, const octomap::point3d& origin, const Eigen::Vector3f* ends, std::size_t n,
                    OctoMapKeying::RayWalk* walks, bool* traced, std::uint32_t* end_runs);

/// One ray's step of startRays after `walks[0..i)` (the scalar code and the vector code's tail).
inline void startRayOf(const OctoMapKeying& keying, const octomap::point3d& origin, const float* xyz, std::size_t i,
                       OctoMapKeying::RayWalk* walks, bool* traced, std::uint32_t* end_runs, RayStarts& found) {
  const float* e = xyz + 3 * i;
  OctoMapKeying::RayWalk& w = walks[i];
  traced[i] = keying.startRay(origin, octomap::point3d(e[0], e[1], e[2]), w);
  if (!traced[i]) {
    w.end = w.current;
    ++found.untraced;
  } else if (i == 0 || !(w.end == walks[i - 1].end)) {
    end_runs[found.end_runs++] = std::uint32_t(i);
  }
}

/// What keysOfPoints found: the box of the keys, how many points had none, how many keys it wrote.
struct PointKeys {
  KeyBox box;
  std::size_t outside = 0;
  std::size_t written = 0;
};
/// A point without a key (outside the key range, or not a number), as keyOfPoint gives it.
constexpr std::uint64_t kNoPointKey = ~std::uint64_t{0};

/// OctoMapKeying::coordToKeyChecked of n points, each key as packVoxelIndex(voxelIndexOfKey(key)):
/// keys[0, written) are, in order, the keys of the points that have one and whose key differs
/// from the point's before (a run of neighbouring pixels in one voxel gives its key once); eight
/// points at a time where the CPU has AVX-512, with the same double-precision operations, so
/// the keys are the same. keys needs room for n.
PointKeys keysOfPoints(const OctoMapKeying& keying, const Eigen::Vector3f* points, std::size_t n, std::uint64_t* keys);

/// One point's key, packed (or kNoPointKey), added to `found`'s box and count.
inline std::uint64_t keyOfPoint(const OctoMapKeying& keying, const Eigen::Vector3f& p, PointKeys& found) {
  octomap::OcTreeKey key;
  if (!keying.coordToKeyChecked(octomap::point3d(p.x(), p.y(), p.z()), key)) {
    ++found.outside;
    return kNoPointKey;
  }
  const VoxelIndex v = voxelIndexOfKey(key);
  found.box.add(v);
  return packVoxelIndex(v);
}

/// keysOfPoints' step for point i: its key written unless it has none or equals `previous`
/// (the point before's key), which becomes its own.
inline void keyOfPointInRun(const OctoMapKeying& keying, const Eigen::Vector3f& p, std::uint64_t& previous, std::uint64_t* keys,
                            PointKeys& found) {
  const std::uint64_t key = keyOfPoint(keying, p, found);
  if (key != kNoPointKey && key != previous) keys[found.written++] = key;
  previous = key;
}

/// Who else writes the bit set a walker marks into while it runs (shared: other threads too).
enum class BitSetSharing { shared, exclusive };

/// Marks in `free` every key that OctoMapKeying::forEachRayKey visits for each started walk
/// (startRay's result; walks of one voxel mark nothing), and hands keys outside free's box to
/// `outside` (all of them when `free` is null). Thread-safe on `free` (many threads may walk
/// into it at once) unless it is declared exclusive (only this call writes it). With `linear`
/// (a LinearBits made like a dense `free`, the calling thread's own; see walksInLinearBits),
/// the walks the vector walker steps by number are marked there instead, for
/// LinearBits::unite to put into `free` afterwards.
void markRayKeys(const OctoMapKeying::RayWalk* walks, std::size_t n, BlockBitSet* free,
                 const std::function<void(const octomap::OcTreeKey&)>& outside,
                 BitSetSharing sharing = BitSetSharing::shared, LinearBits* linear = nullptr);

/// Whether markRayKeys into `free` would mark in a LinearBits given one, and one is worth
/// making: the vector walker on a dense set of up to LinearBits::kMaxVoxels voxels.
bool walksInLinearBits(const BlockBitSet& free);

/// Marks in `free` every voxel of each walk (startVoxelWalk's result), first and last voxel
/// included, and hands voxels outside free's box to `outside` (all of them when `free` is
/// null). Thread-safe on `free` unless it is declared exclusive (only this call writes it).
void markVoxelWalks(const VoxelWalk* walks, std::size_t n, BlockBitSet* free,
                    const std::function<void(const VoxelIndex&)>& outside,
                    BitSetSharing sharing = BitSetSharing::shared);

}  // namespace rangemap::detail
