#include "ScanRays.h"

#include "BlockBitSet.h"
#include "EndVoxels.h"
#include "PackedVoxelIndex.h"
#include "ThreadArena.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>
#include <optional>

namespace rangemap::detail {
namespace {

constexpr std::size_t kPointGrain = 16384;  // points per task

/// One ray per distinct (end voxel, hit) pair, to the voxel centre, keeping the largest σ (the
/// uncertainty model's rays, and scans whose box is too large for bits).
void discretizeRays(std::vector<RayEnd>& rays, double resolution) {
  std::sort(rays.begin(), rays.end(), [](const RayEnd& a, const RayEnd& b) {
    return std::make_pair(packVoxelIndex(a.index), a.hit) < std::make_pair(packVoxelIndex(b.index), b.hit);
  });
  std::vector<RayEnd> unique;
  for (const RayEnd& r : rays) {
    if (!unique.empty() && unique.back().index == r.index && unique.back().hit == r.hit) {
      unique.back().sigma = std::max(unique.back().sigma, r.sigma);
      continue;
    }
    unique.push_back({voxelCentre(r.index, resolution), r.index, r.hit, r.sigma});
  }
  rays.swap(unique);
}

// Kept out of line so that rayEndOf's common path inlines into the per-point loops.
[[gnu::noinline]] void cutAtMaxRange(const Eigen::Vector3d& origin, double max_range, double range_squared,
                                     double inv_resolution, RayEnd& out) {
  out.end = origin + (out.end - origin) * (max_range / std::sqrt(range_squared));
  voxelIndexOf(out.end, inv_resolution, out.index);
  out.hit = false;
}

/// Where the ray to one point ends: the point itself, or cut at max range (then not a hit).
/// False for a point outside the addressable range.
inline bool rayEndOf(const Eigen::Vector3f& point, const Eigen::Vector3d& origin, const OccupancyOptions& options,
                     double inv_resolution, RayEnd& out) {
  if (!voxelIndexOf(point, inv_resolution, out.index)) return false;
  out.end = point.cast<double>();
  out.hit = true;
  out.sigma = 0.0f;
  if (options.max_range_m < 0) return true;
  const double range_squared = (out.end - origin).squaredNorm();
  if (range_squared > options.max_range_m * options.max_range_m) {
    cutAtMaxRange(origin, options.max_range_m, range_squared, inv_resolution, out);
  }
  return true;
}

/// The scan's free rays (Scan::free_ends): cut at max range like any ray and never a hit; ends
/// outside the addressable range are counted and dropped.
std::vector<RayEnd> freeRaysOf(const Scan& scan, const Eigen::Vector3d& origin, const OccupancyOptions& options,
                               double inv_resolution, InsertStats& stats) {
  std::vector<RayEnd> rays;
  rays.reserve(scan.free_ends.size());
  RayEnd ray;
  for (const Eigen::Vector3f& end : scan.free_ends) {
    if (!rayEndOf(end, origin, options, inv_resolution, ray)) {
      ++stats.out_of_bounds;
      continue;
    }
    if (!ray.hit) ++stats.clipped;
    ray.hit = false;
    rays.push_back(ray);
  }
  return rays;
}

/// The scan's rays: cut at max range, σ from the scan when the uncertainty model is on, then its
/// free rays; points outside the addressable range are counted and dropped.
std::vector<RayEnd> raysOf(const Scan& scan, const Eigen::Vector3d& origin, const OccupancyOptions& options,
                           double inv_resolution, bool uncertain, InsertStats& stats) {
  std::vector<RayEnd> rays;
  rays.reserve(scan.size());
  RayEnd ray;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!rayEndOf(scan.points[i], origin, options, inv_resolution, ray)) {
      ++stats.out_of_bounds;
      continue;
    }
    if (!ray.hit) ++stats.clipped;
    if (uncertain && ray.hit) ray.sigma = std::max(0.0f, scan.sigmas[i]);
    rays.push_back(ray);
  }
  const std::vector<RayEnd> free = freeRaysOf(scan, origin, options, inv_resolution, stats);
  rays.insert(rays.end(), free.begin(), free.end());
  return rays;
}

// A point's end voxel, packed, with this bit set when its ray is cut at max range.
constexpr std::uint64_t kCutBit = std::uint64_t{1} << 63;

/// A run of end voxels in `ends`, each unlike the one before it.
struct EndRun {
  std::size_t begin, count;
};

/// The end voxels' box, their runs, and what was counted on the way.
struct EndBox {
  KeyBox box;
  std::size_t valid = 0, clipped = 0;
  std::vector<EndRun> runs;
  void add(const EndBox& other) {
    box.add(other.box);
    valid += other.valid;
    clipped += other.clipped;
    runs.insert(runs.end(), other.runs.begin(), other.runs.end());
  }
};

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

/// Every point's end voxel packed into `ends` (kNoEnd outside the addressable range, kCutBit
/// set where the ray is cut at max range), in parallel, then reduced to runs without repeats
/// (withoutRepeats), and the box of those voxels.
EndBox packRayEnds(const Scan& scan, const Eigen::Vector3d& origin, const OccupancyOptions& options, double inv_resolution,
                   int threads, std::vector<std::uint64_t>& ends) {
  const std::size_t n = scan.size();
  ends.resize(n);  // every entry is written below; kept between scans to spare the page faults
  tbb::enumerable_thread_specific<EndBox> boxes;
  parallelFor(threads, n, kPointGrain, [&](const tbb::blocked_range<std::size_t>& range) {
    const std::size_t begin = range.begin(), count = range.size();
    const EndVoxelBox run = packEndVoxels(scan.points.data() + begin, count, inv_resolution, ends.data() + begin);
    EndBox local{run.box, run.valid, 0, {}};
    if (options.max_range_m >= 0) {
      // Rays longer than max_range_m end where they are cut, inside the box of origin and point.
      const double limit = options.max_range_m * options.max_range_m;
      RayEnd ray;
      for (std::size_t i = begin; i != begin + count; ++i) {
        if (ends[i] == kNoEnd || (scan.points[i].cast<double>() - origin).squaredNorm() <= limit) continue;
        rayEndOf(scan.points[i], origin, options, inv_resolution, ray);
        ends[i] = packVoxelIndex(ray.index) | kCutBit;
        local.box.add(ray.index);
        ++local.clipped;
      }
    }
    local.runs.push_back(withoutRepeats(ends.data(), begin, count));
    boxes.local().add(local);
  });
  return boxes.combine([](EndBox a, const EndBox& b) {
    a.add(b);
    return a;
  });
}

/// One ray per distinct (end voxel, hit) pair straight from the scan, without materialising a
/// ray per point: a parallel pass finds every point's end voxel and their box, a second marks
/// them in bits (free rays among the cut ones). Nothing when the box is too large for bits (the
/// caller then sorts).
std::optional<std::vector<RayEnd>> distinctRaysOf(const Scan& scan, const Eigen::Vector3d& origin,
                                                  const OccupancyOptions& options, double inv_resolution, int threads,
                                                  std::vector<std::uint64_t>& ends, InsertStats& stats) {
  const std::size_t n = scan.size();
  EndBox box = packRayEnds(scan, origin, options, inv_resolution, threads, ends);
  InsertStats free_stats;
  const std::vector<RayEnd> free = freeRaysOf(scan, origin, options, inv_resolution, free_stats);
  for (const RayEnd& r : free) box.box.add(r.index);
  if (box.valid == 0 || !BlockBitSet::fits(box.box.lo, box.box.hi)) {
    return std::nullopt;
  }
  stats.out_of_bounds += n - box.valid + free_stats.out_of_bounds;
  stats.clipped += box.clipped + free_stats.clipped;
  BlockBitSet hits(box.box.lo, box.box.hi), cuts(box.box.lo, box.box.hi);
  for (const RayEnd& r : free) cuts.insert(r.index);
  parallelFor(threads, box.runs.size(), 1, [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t r = range.begin(); r != range.end(); ++r) {
      const EndRun run = box.runs[r];
      for (std::size_t i = run.begin; i != run.begin + run.count; ++i) {
        const std::uint64_t end = ends[i];
        (end & kCutBit ? cuts : hits).insert(unpackVoxelIndex(end & ~kCutBit));
      }
    }
  });
  const double res = 1.0 / inv_resolution;
  std::vector<RayEnd> rays;
  rays.reserve(hits.count() + cuts.count());
  hits.forEach([&](const VoxelIndex& v) { rays.push_back({voxelCentre(v, res), v, true, 0.0f}); });
  cuts.forEach([&](const VoxelIndex& v) { rays.push_back({voxelCentre(v, res), v, false, 0.0f}); });
  return rays;
}


}  // namespace

std::vector<RayEnd> scanRays(const Scan& scan, const Eigen::Vector3d& origin, const OccupancyOptions& options,
                             double inv_resolution, const ScanRayOptions& how, std::vector<std::uint64_t>& ends,
                             InsertStats& stats) {
  if (how.discretize && !how.uncertain) {
    if (auto distinct = distinctRaysOf(scan, origin, options, inv_resolution, how.threads, ends, stats)) return std::move(*distinct);
  }
  std::vector<RayEnd> rays = raysOf(scan, origin, options, inv_resolution, how.uncertain, stats);
  if (how.discretize) discretizeRays(rays, 1.0 / inv_resolution);
  return rays;
}

KeyBox rayBox(const std::vector<RayEnd>& rays, const VoxelIndex& origin_index, double extent, double inv_resolution) {
  KeyBox box = KeyBox::around(origin_index);
  int band_voxels = 1;
  for (const RayEnd& r : rays) {
    box.add(r.index);
    band_voxels = std::max(band_voxels, 1 + int(std::ceil(extent * r.sigma * inv_resolution)));
  }
  return box.widened(band_voxels);
}

}  // namespace rangemap::detail
