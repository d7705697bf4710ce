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
/// a hit with the Gaussian weight of the voxel's distance to r. The voxel holding the end point
/// holds the surface, a full hit whatever σ, and every voxel the ray crosses before it is free
/// or in the band: as σ vanishes this is the point-hit model, also when an end point lies more
/// than a band from its voxel's centre (a σ below half a voxel once left such end voxels with no
/// update at all).
void traceUncertainRay(const TraceContext& ctx, const RayEnd& ray, VoxelUpdateSet& updates, BandSums& bands) {
  const double range = (ray.end - ctx.origin).norm();
  const Eigen::Vector3d dir = (ray.end - ctx.origin) / std::max(range, 1e-9);
  const double band = ctx.extent * ray.sigma;
  const Eigen::Vector3d far_end = ctx.origin + dir * (range + band);
  VoxelIndex far_index;
  if (!voxelIndexOf(far_end, ctx.inv_resolution, far_index)) far_index = ray.index;
  bool past_end = false;
  walkVoxels(ctx.origin, far_end, ctx.resolution, ctx.origin_index, far_index, [&](const VoxelIndex& v) {
    const bool end_voxel = v == ray.index;
    const double t = (voxelCentre(v, ctx.resolution) - ctx.origin).dot(dir);
    if (!end_voxel && t > range + band && past_end) return false;
    // A voxel crossed before the end voxel whose centre projects beyond the band (a corner) is
    // crossed in front of the surface: free, as the point-hit model has it.
    if (!end_voxel && (t < range - band || t > range + band)) {
      updates.markFree(v);
      return true;
    }
    past_end = past_end || end_voxel;
    updates.markOccupied(v);  // band voxels take no plain free update
    BandSum& b = bands[packVoxelIndex(v)];
    const double delta = (t - range) / ray.sigma;
    b.sum += end_voxel ? ctx.hit : ctx.miss + (ctx.hit - ctx.miss) * std::exp(-0.5 * delta * delta);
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
