#include "DistinctEnds.h"

#include "BlockBitSet.h"
#include "EndVoxels.h"
#include "PackedVoxelIndex.h"
#include "ThreadArena.h"

#include <tbb/blocked_range.h>

#include <cmath>

namespace rangemap::detail {
namespace {

/// Neighbouring points of a depth image mostly share their end voxel: the range's end voxels
/// moved to its start without repeats in a row and without kNoEnd (branch-free), as a run.
EndRun withoutRepeats(std::uint64_t* ends, std::size_t begin, std::size_t count) {
  std::size_t kept = 0;
  std::uint64_t previous = kNoEnd;
  for (std::size_t i = begin; i != begin + count; ++i) {
    const std::uint64_t end = ends[i];
    ends[begin + kept] = end;
    const bool fresh = end != kNoEnd && end != previous;
    kept += fresh;
    previous = end == kNoEnd ? previous : end;
  }
  return {begin, kept};
}

/// Marks each run's voxels in the bits of its kind.
void markEnds(const std::uint64_t* ends, const EndBox& box, int threads, BlockBitSet& hits, BlockBitSet& cuts) {
  if (threads == 1) {
    for (const EndRun& run : box.runs) {
      for (std::size_t i = run.begin; i != run.begin + run.count; ++i) {
        (ends[i] & kCutBit ? cuts : hits).insertExclusive(unpackVoxelIndex(ends[i] & ~kCutBit));
      }
    }
    return;
  }
  parallelFor(threads, box.runs.size(), 1, [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t r = range.begin(); r != range.end(); ++r) {
      const EndRun run = box.runs[r];
      for (std::size_t i = run.begin; i != run.begin + run.count; ++i) {
        (ends[i] & kCutBit ? cuts : hits).insert(unpackVoxelIndex(ends[i] & ~kCutBit));
      }
    }
  });
}

}  // namespace

void EndBox::add(const EndBox& other) {
  box.add(other.box);
  valid += other.valid;
  clipped += other.clipped;
  runs.insert(runs.end(), other.runs.begin(), other.runs.end());
}

void cutAtMaxRange(const Eigen::Vector3d& origin, double max_range, double range_squared, double inv_resolution, RayEnd& out) {
  out.end = origin + (out.end - origin) * (max_range / std::sqrt(range_squared));
  voxelIndexOf(out.end, inv_resolution, out.index);
  out.hit = false;
}

EndBox packEndRun(const Eigen::Vector3f* points, std::size_t count, const Eigen::Vector3d& origin, double max_range_m,
                  double inv_resolution, std::uint64_t* ends, std::size_t at) {
  std::uint64_t* out = ends + at;
  const EndVoxelBox packed = packEndVoxels(points, count, inv_resolution, out);
  EndBox run{packed.box, packed.valid, 0, {}};
  if (max_range_m >= 0) {
    // Rays longer than max_range_m end where they are cut, inside the box of origin and point.
    const double limit = max_range_m * max_range_m;
    RayEnd ray;
    for (std::size_t i = 0; i != count; ++i) {
      if (out[i] == kNoEnd || (points[i].cast<double>() - origin).squaredNorm() <= limit) continue;
      rayEndOf(points[i], origin, max_range_m, inv_resolution, ray);
      out[i] = packVoxelIndex(ray.index) | kCutBit;
      run.box.add(ray.index);
      ++run.clipped;
    }
  }
  run.runs.push_back(withoutRepeats(ends, at, count));
  return run;
}

std::vector<RayEnd> freeRaysOf(const Scan& scan, const Eigen::Vector3d& origin, double max_range_m, double inv_resolution,
                               InsertStats& stats) {
  std::vector<RayEnd> rays;
  rays.reserve(scan.free_ends.size());
  RayEnd ray;
  for (const Eigen::Vector3f& end : scan.free_ends) {
    if (!rayEndOf(end, origin, max_range_m, inv_resolution, ray)) {
      ++stats.out_of_bounds;
      continue;
    }
    if (!ray.hit) ++stats.clipped;
    ray.hit = false;
    rays.push_back(ray);
  }
  return rays;
}

bool distinctEndKeys(const std::uint64_t* ends, const EndBox& box, const std::vector<RayEnd>& free, int threads,
                     DistinctEndKeys& out) {
  out.keys.clear();
  out.hits = 0;
  KeyBox all = box.box;
  for (const RayEnd& r : free) all.add(r.index);
  if (box.valid == 0 || !BlockBitSet::fits(all.lo, all.hi)) return false;
  BlockBitSet hits(all.lo, all.hi), cuts(all.lo, all.hi);
  for (const RayEnd& r : free) cuts.insertExclusive(r.index);
  markEnds(ends, box, threads, hits, cuts);
  out.keys.reserve(hits.count() + cuts.count());
  hits.forEach([&](const VoxelIndex& v) { out.keys.push_back(packVoxelIndex(v)); });
  out.hits = out.keys.size();
  cuts.forEach([&](const VoxelIndex& v) { out.keys.push_back(packVoxelIndex(v)); });
  return true;
}

std::vector<RayEnd> raysOfDistinctEnds(const std::vector<std::uint64_t>& keys, std::size_t hits, double resolution) {
  std::vector<RayEnd> rays;
  rays.reserve(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const VoxelIndex v = unpackVoxelIndex(keys[i]);
    rays.push_back({voxelCentre(v, resolution), v, i < hits, 0.0f});
  }
  return rays;
}

}  // namespace rangemap::detail
