#include "ScanRays.h"

#include "DistinctEnds.h"
#include "PackedVoxelIndex.h"
#include "ThreadArena.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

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

/// A point's σ for the range sensor model; a NaN, infinite or negative one is refused rather than
/// taken as 0 (a plain hit) or as a band over the whole map.
float checkedSigma(float sigma, std::size_t point) {
  if (!(std::isfinite(sigma) && sigma >= 0)) {
    throw std::invalid_argument("range sensor model: the scan's sigma of point " + std::to_string(point) + " is " +
                                std::to_string(sigma) + " (must be a finite number >= 0)");
  }
  return sigma;
}

/// The scan's rays: cut at max range, σ from the scan when the uncertainty model is on, then its
/// free rays; points outside the addressable range are counted and dropped.
std::vector<RayEnd> raysOf(const Scan& scan, const Eigen::Vector3d& origin, const OccupancyOptions& options,
                           double inv_resolution, bool uncertain, InsertStats& stats) {
  std::vector<RayEnd> rays;
  rays.reserve(scan.size());
  RayEnd ray;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!rayEndOf(scan.points[i], origin, options.max_range_m, inv_resolution, ray)) {
      ++stats.out_of_bounds;
      continue;
    }
    if (!ray.hit) ++stats.clipped;
    if (uncertain && ray.hit) ray.sigma = checkedSigma(scan.sigmas[i], i);
    rays.push_back(ray);
  }
  const std::vector<RayEnd> free = freeRaysOf(scan, origin, options.max_range_m, inv_resolution, stats);
  rays.insert(rays.end(), free.begin(), free.end());
  return rays;
}

/// Every point's end voxel packed into `ends` in parallel, a run of them without repeats per
/// task (packEndRun), and the box of those voxels.
EndBox packRayEnds(const Scan& scan, const Eigen::Vector3d& origin, const OccupancyOptions& options, double inv_resolution,
                   int threads, std::vector<std::uint64_t>& ends) {
  ends.resize(scan.size());  // every entry is written below; kept between scans to spare the page faults
  tbb::enumerable_thread_specific<EndBox> boxes;
  parallelFor(threads, scan.size(), kPointGrain, [&](const tbb::blocked_range<std::size_t>& range) {
    boxes.local().add(packEndRun(scan.points.data() + range.begin(), range.size(), origin, options.max_range_m, inv_resolution,
                                 ends.data(), range.begin()));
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
  const EndBox box = packRayEnds(scan, origin, options, inv_resolution, threads, ends);
  InsertStats free_stats;
  const std::vector<RayEnd> free = freeRaysOf(scan, origin, options.max_range_m, inv_resolution, free_stats);
  DistinctEndKeys distinct;
  if (!distinctEndKeys(ends.data(), box, free, threads, distinct)) return std::nullopt;
  stats.out_of_bounds += scan.size() - box.valid + free_stats.out_of_bounds;
  stats.clipped += box.clipped + free_stats.clipped;
  std::vector<RayEnd> rays;
  raysOfDistinctEnds(distinct.keys, distinct.hits, 1.0 / inv_resolution, rays);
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
    // Past the key range a wider band reaches nothing more, and an int could not hold it.
    band_voxels = std::max(band_voxels, 1 + int(std::min(std::ceil(extent * r.sigma * inv_resolution), 65536.0)));
  }
  return box.widened(band_voxels);
}

KeyBox rayBox(const KeyBox& ends, const VoxelIndex& origin_index) {
  KeyBox box = KeyBox::around(origin_index);
  box.add(ends);
  return box.widened(1);  // rayBox's band for σ = 0
}

}  // namespace rangemap::detail
