#include "OctoMapUpdate.h"

#include "BoxBitSet.h"
#include "OctoMapRayKernel.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <iterator>

namespace rangemap::detail {
namespace {

constexpr std::size_t kGrain = 512;

std::uint64_t packKey(const octomap::OcTreeKey& k) {
  return (std::uint64_t{k[2]} << 32) | (std::uint64_t{k[1]} << 16) | k[0];
}
octomap::OcTreeKey unpackKey(std::uint64_t v) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(v & 0xFFFF),
                            static_cast<octomap::key_type>((v >> 16) & 0xFFFF),
                            static_cast<octomap::key_type>(v >> 32));
}

/// One ray of the scan: where it ends (cut at max range or not) and whether that end is a hit.
struct Ray {
  octomap::point3d end;
  bool hit;
};

/// End points as OctoMap's computeDiscreteUpdate makes them: one per distinct voxel, at the
/// voxel centre. The order differs from OctoMap's, which does not change the resulting sets.
std::vector<octomap::point3d> endPoints(const OctoMapKeying& keying, const Scan& scan, bool discretize,
                                        InsertStats& stats) {
  std::vector<octomap::point3d> out;
  out.reserve(scan.size());
  std::vector<std::uint64_t> keys;
  for (const Eigen::Vector3f& p : scan.points) {
    const octomap::point3d q(p.x(), p.y(), p.z());
    octomap::OcTreeKey k;
    if (!keying.coordToKeyChecked(q, k)) {
      ++stats.out_of_bounds;
      continue;
    }
    if (discretize) {
      keys.push_back(packKey(k));
    } else {
      out.push_back(q);
    }
  }
  if (discretize) {
    // Distinct end voxels: in a bit box when it is small enough, else by sorting.
    Eigen::Vector3i lo(65535, 65535, 65535), hi(0, 0, 0);
    for (std::uint64_t k : keys) {
      const Eigen::Vector3i v = OctoMapScanUpdate::toIndex(unpackKey(k));
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    if (!keys.empty() && BoxBitSet::volume(lo, hi) <= RasterVoxelUpdateSet::kMaxBitSetVoxels) {
      BoxBitSet distinct(lo, hi);
      for (std::uint64_t k : keys) distinct.insert(OctoMapScanUpdate::toIndex(unpackKey(k)));
      distinct.forEach([&](const Eigen::Vector3i& v) { out.push_back(keying.keyToCoord(OctoMapScanUpdate::toKey(v))); });
    } else {
      std::sort(keys.begin(), keys.end());
      keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
      for (std::uint64_t k : keys) out.push_back(keying.keyToCoord(unpackKey(k)));
    }
  }
  return out;
}

std::vector<Ray> cutRays(const octomap::point3d& origin, const std::vector<octomap::point3d>& ends,
                         double max_range, InsertStats& stats) {
  std::vector<Ray> rays;
  rays.reserve(ends.size());
  for (const octomap::point3d& p : ends) {
    if (max_range < 0.0 || (p - origin).norm() <= max_range) {
      rays.push_back({p, true});
    } else {
      const octomap::point3d direction = (p - origin).normalized();
      rays.push_back({origin + direction * static_cast<float>(max_range), false});
      ++stats.clipped;
    }
  }
  return rays;
}

/// The key box of the origin and every ray end, widened by 2 voxels for DDA rounding.
void keyBox(const OctoMapKeying& keying, const octomap::OcTreeKey& origin_key, const std::vector<Ray>& rays,
            octomap::OcTreeKey& lo, octomap::OcTreeKey& hi) {
  lo = hi = origin_key;
  octomap::OcTreeKey k(0, 0, 0);
  for (const Ray& r : rays) {
    if (!keying.coordToKeyChecked(r.end, k)) continue;
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], k[i]);
      hi[i] = std::max(hi[i], k[i]);
    }
  }
  for (int i = 0; i < 3; ++i) {
    lo[i] = static_cast<octomap::key_type>(std::max(0, lo[i] - 2));
    hi[i] = static_cast<octomap::key_type>(std::min(65535, hi[i] + 2));
  }
}

}  // namespace

OctoMapScanUpdate::OctoMapScanUpdate(const OctoMapKeying& keying, const Scan& scan, double max_range,
                                     bool discretize, int threads) {
  stats_.points = scan.size();
  const octomap::point3d origin(scan.origin.x(), scan.origin.y(), scan.origin.z());
  octomap::OcTreeKey origin_key;
  if (!keying.coordToKeyChecked(origin, origin_key)) {
    stats_.out_of_bounds = scan.size();
    return;
  }
  const std::vector<Ray> rays = cutRays(origin, endPoints(keying, scan, discretize, stats_), max_range, stats_);

  octomap::OcTreeKey lo, hi;
  keyBox(keying, origin_key, rays, lo, hi);
  voxels_.emplace(toIndex(lo), toIndex(hi));
  std::atomic<std::size_t> out_of_bounds{0};
  const std::function<void(const octomap::OcTreeKey&)> mark_outside = [&](const octomap::OcTreeKey& k) {
    voxels_->markFree(toIndex(k));
  };
  auto trace = [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<OctoMapKeying::RayWalk> walks;
    walks.reserve(range.size());
    std::size_t missed = 0;
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const Ray& ray = rays[i];
      OctoMapKeying::RayWalk walk;
      const bool traced = keying.startRay(origin, ray.end, walk);
      if (traced) walks.push_back(walk);
      octomap::OcTreeKey end_key;
      if (ray.hit && keying.coordToKeyChecked(ray.end, end_key)) {
        voxels_->markOccupied(toIndex(end_key));
      } else if (!traced) {
        ++missed;
      }
    }
    if (BoxBitSet* free = voxels_->freeBitsCoveringTheBox()) {
      markRayKeys(walks.data(), walks.size(), *free, mark_outside);
    } else {
      for (OctoMapKeying::RayWalk& walk : walks) {
        if (walk.current == walk.end) continue;
        do {
          mark_outside(walk.current);
        } while (OctoMapKeying::nextRayKey(walk));
      }
    }
    if (missed) out_of_bounds.fetch_add(missed, std::memory_order_relaxed);
  };
  const int concurrency = threads > 0 ? threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(concurrency);
  arena.execute([&] { tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.size(), kGrain), trace); });
  stats_.out_of_bounds += out_of_bounds.load();
  voxels_->finish();
  stats_.free_updates = voxels_->freeCount();
  stats_.occupied_updates = voxels_->occupiedCount();
}

}  // namespace rangemap::detail
