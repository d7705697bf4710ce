#include "RayTracing.h"

#include "PackedVoxelIndex.h"
#include "RayKernels.h"
#include "ThreadArena.h"
#include "ThreadBits.h"

#include <rangemap/maps/VoxelWalk.h>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

namespace rangemap::detail {
namespace {

constexpr std::size_t kGrain = 256;  // rays per task

/// An uncertain range r ± σ: free up to r − band; within ±band the update blends from a miss to
/// a hit with the Gaussian weight of the voxel's distance to r.
void traceUncertainRay(const TraceContext& ctx, const RayEnd& ray, VoxelUpdateSet& updates, BandSums& bands) {
  const double range = (ray.end - ctx.origin).norm();
  const Eigen::Vector3d dir = (ray.end - ctx.origin) / std::max(range, 1e-9);
  const double band = ctx.extent * ray.sigma;
  const Eigen::Vector3d far_end = ctx.origin + dir * (range + band);
  VoxelIndex far_index;
  if (!voxelIndexOf(far_end, ctx.inv_resolution, far_index)) far_index = ray.index;
  walkVoxels(ctx.origin, far_end, ctx.resolution, ctx.origin_index, far_index, [&](const VoxelIndex& v) {
    const double t = (voxelCentre(v, ctx.resolution) - ctx.origin).dot(dir);
    if (t < range - band) {
      updates.markFree(v);
      return true;
    }
    if (t > range + band) return false;
    const double delta = (t - range) / ray.sigma;
    updates.markOccupied(v);  // band voxels take no plain free update
    BandSum& b = bands[packVoxelIndex(v)];
    b.sum += ctx.miss + (ctx.hit - ctx.miss) * std::exp(-0.5 * delta * delta);
    ++b.count;
    return true;
  });
}

}  // namespace

BandSums traceRays(const TraceContext& ctx, const std::vector<RayEnd>& rays, int threads, VoxelUpdateSet& updates) {
  tbb::enumerable_thread_specific<BandSums> bands;
  BlockBitSet* free = updates.freeBitsCoveringTheBox();
  const std::function<void(const VoxelIndex&)> mark_listed = [&](const VoxelIndex& v) { updates.markFree(v); };
  // Uncertain rays set their free bits in `free` itself, from any thread.
  const bool uncertain = std::any_of(rays.begin(), rays.end(), [](const RayEnd& r) { return r.sigma > 0.0f; });
  ThreadBits marks(free, threads, uncertain);
  parallelFor(threads, rays.size(), kGrain, [&](const tbb::blocked_range<std::size_t>& range) {
    // Point rays go to the batch walker (eight at a time where the CPU has AVX-512): free up to
    // the end voxel, which is occupied for a hit (occupied wins over free in finish()) and free
    // for a ray cut at max range.
    std::vector<VoxelWalk> walks;
    walks.reserve(range.size());
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const RayEnd& ray = rays[i];
      if (ray.sigma > 0.0f) {
        traceUncertainRay(ctx, ray, updates, bands.local());
        continue;
      }
      walks.push_back(startVoxelWalk(ctx.origin, ray.end, ctx.resolution, ctx.origin_index, ray.index));
      if (ray.hit) updates.markOccupied(ray.index);
    }
    markVoxelWalks(walks.data(), walks.size(), marks.local(), mark_listed, marks.sharing());
  });
  marks.unite();
  updates.finish();
  BandSums merged;
  for (auto& local : bands) {
    for (const auto& [key, b] : local) {
      BandSum& total = merged[key];
      total.sum += b.sum;
      total.count += b.count;
    }
  }
  return merged;
}


}  // namespace rangemap::detail
