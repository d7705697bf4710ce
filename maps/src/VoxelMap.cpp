#include <rangemap/maps/VoxelMap.h>

#include "EndVoxels.h"
#include "PackedVoxelIndex.h"
#include "RayKernels.h"
#include "ThreadArena.h"
#include "VoxelUpdateSet.h"

#include <rangemap/observation/DepthProjection.h>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>

namespace rangemap {
namespace {

constexpr std::size_t kGrain = 256;        // rays per task
constexpr std::size_t kPointGrain = 16384;  // points per task
// Up to this size (1 MB) each thread walking a scan may keep a copy of the free bits.
constexpr std::size_t kMaxOwnBitWords = std::size_t{1} << 17;

/// One ray to cast: its end (cut at max range or not), the end's voxel, whether the end is a
/// hit, and the range σ of the uncertainty model (0: point hit).
struct RayEnd {
  Eigen::Vector3d end;
  VoxelIndex index;
  bool hit;
  float sigma;
};

// Voxel indices are within ±2^20 (voxelIndexOf), block indices within ±2^17: both pack.
using detail::packVoxelIndex;
using detail::unpackVoxelIndex;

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

template <class Body>
void parallelFor(int threads, std::size_t n, std::size_t grain, Body&& body) {
  detail::inThreadArena(threads, [&] { tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain), body); });
}

}  // namespace

VoxelMap::VoxelMap(const OccupancyOptions& options, const Eigen::Vector3d& map_origin)
    : options_(options), map_origin_(map_origin), inv_resolution_(1.0 / options.resolution) {
  options_.validate();
  hit_ = logOdds(options_.prob_hit);
  miss_ = logOdds(options_.prob_miss);
  clamp_min_ = logOdds(options_.clamp_min);
  clamp_max_ = logOdds(options_.clamp_max);
  occupied_log_odds_ = logOdds(options_.occupancy_threshold);
}

std::uint64_t VoxelMap::blockKey(const VoxelIndex& index) {
  return packVoxelIndex(VoxelIndex(index.x() >> kBlockBits, index.y() >> kBlockBits, index.z() >> kBlockBits));
}

namespace {
// A map block and a bit-set block share one layout, so that updates go block to block.
static_assert(detail::BlockBitSet::kBits == VoxelMap::kBlockBits);
int localOffset(const VoxelIndex& v) { return detail::BlockBitSet::localIndex(v); }
}  // namespace

VoxelMap::Block& VoxelMap::blockAt(std::uint64_t key) {
  auto& slot = blocks_[key];
  if (!slot) slot = std::make_unique<Block>();
  return *slot;
}

Voxel& VoxelMap::touch(const VoxelIndex& index) {
  const std::uint64_t key = blockKey(index);
  if (key != last_key_) {
    last_block_ = &blockAt(key);
    last_key_ = key;
  }
  return last_block_->voxels[static_cast<std::size_t>(localOffset(index))];
}

void VoxelMap::applyFree(Voxel& v) const {
  v.known = true;
  v.log_odds = std::max(clamp_min_, v.log_odds + miss_);
}

void VoxelMap::applyHit(Voxel& v, float update) const {
  v.known = true;
  v.log_odds = std::clamp(v.log_odds + update, clamp_min_, clamp_max_);
  if (update > 0 && v.hit_count < 65535) ++v.hit_count;
}

namespace {
template <class Visit>
void forEachBit(const std::uint64_t* words, Visit&& visit) {
  for (int w = 0; w < detail::BlockBitSet::kWordsPerBlock; ++w) {
    for (std::uint64_t bits = words[w]; bits; bits &= bits - 1) visit(64 * w + __builtin_ctzll(bits));
  }
}
}  // namespace

void VoxelMap::applyUpdates(const detail::VoxelUpdateSet& updates, const std::function<float(const VoxelIndex&)>& hit_update) {
  // The bit sets' blocks are the map's blocks: look each up once (serially: the hash map is not
  // thread-safe), then update them in parallel. A voxel is never both free and occupied here.
  if (const detail::BlockBitSet* free = updates.freeBits()) {
    const detail::BlockBitSet& occupied = *updates.occupiedBits();
    std::vector<std::pair<std::size_t, Block*>> work;
    for (std::size_t b = 0; b < free->blockCount(); ++b) {
      if (free->blockEmpty(b) && occupied.blockEmpty(b)) continue;
      work.emplace_back(b, &blockAt(packVoxelIndex(free->blockCoordinates(b))));
    }
    parallelFor(threads_, work.size(), 8, [&](const tbb::blocked_range<std::size_t>& range) {
      for (std::size_t k = range.begin(); k != range.end(); ++k) {
        const auto [b, block] = work[k];
        forEachBit(free->blockWords(b), [&](int i) { applyFree(block->voxels[std::size_t(i)]); });
        const VoxelIndex base = free->blockCoordinates(b) * kBlockSize;
        forEachBit(occupied.blockWords(b), [&](int i) {
          applyHit(block->voxels[std::size_t(i)], hit_update(base + detail::BlockBitSet::localVoxel(i)));
        });
      }
    });
  }
  updates.forEachListedFree([&](const VoxelIndex& v) { applyFree(touch(v)); });
  updates.forEachListedOccupied([&](const VoxelIndex& v) { applyHit(touch(v), hit_update(v)); });
}

namespace {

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
  if (options.max_range < 0) return true;
  const double range_squared = (out.end - origin).squaredNorm();
  if (range_squared > options.max_range * options.max_range) {
    cutAtMaxRange(origin, options.max_range, range_squared, inv_resolution, out);
  }
  return true;
}

/// The scan's rays: cut at max range, σ from the scan when the uncertainty model is on; points
/// outside the addressable range are counted and dropped.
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
  return rays;
}

// A point's end voxel, packed, with this bit set when its ray is cut at max range.
constexpr std::uint64_t kCutBit = std::uint64_t{1} << 63;

/// The end voxels' box and what was counted on the way, per thread.
struct EndBox {
  VoxelIndex lo = VoxelIndex::Constant(std::numeric_limits<int>::max());
  VoxelIndex hi = VoxelIndex::Constant(std::numeric_limits<int>::min());
  std::size_t valid = 0, clipped = 0;
};

/// One ray per distinct (end voxel, hit) pair straight from the scan, without materialising a
/// ray per point: a parallel pass finds every point's end voxel and their box, a second marks
/// them in bits. Nothing when the box is too large for bits (the caller then sorts).
std::optional<std::vector<RayEnd>> distinctRaysOf(const Scan& scan, const Eigen::Vector3d& origin,
                                                  const OccupancyOptions& options, double inv_resolution, int threads,
                                                  std::vector<std::uint64_t>& ends, InsertStats& stats) {
  const std::size_t n = scan.size();
  ends.resize(n);  // every entry is written below; kept between scans to spare the page faults
  tbb::enumerable_thread_specific<EndBox> boxes;
  parallelFor(threads, n, kPointGrain, [&](const tbb::blocked_range<std::size_t>& range) {
    const std::size_t begin = range.begin(), count = range.size();
    const detail::EndVoxelBox run = detail::packEndVoxels(scan.points.data() + begin, count, inv_resolution, ends.data() + begin);
    EndBox local{run.lo, run.hi, run.valid, 0};
    if (options.max_range >= 0) {
      // Rays longer than max_range end where they are cut, inside the box of origin and point.
      const double limit = options.max_range * options.max_range;
      RayEnd ray;
      for (std::size_t i = begin; i != begin + count; ++i) {
        if (ends[i] == detail::kNoEnd || (scan.points[i].cast<double>() - origin).squaredNorm() <= limit) continue;
        rayEndOf(scan.points[i], origin, options, inv_resolution, ray);
        ends[i] = packVoxelIndex(ray.index) | kCutBit;
        local.lo = local.lo.cwiseMin(ray.index);
        local.hi = local.hi.cwiseMax(ray.index);
        ++local.clipped;
      }
    }
    EndBox& box = boxes.local();
    box.lo = box.lo.cwiseMin(local.lo);
    box.hi = box.hi.cwiseMax(local.hi);
    box.valid += local.valid;
    box.clipped += local.clipped;
  });
  const EndBox box = boxes.combine([](EndBox a, const EndBox& b) {
    a.lo = a.lo.cwiseMin(b.lo);
    a.hi = a.hi.cwiseMax(b.hi);
    a.valid += b.valid;
    a.clipped += b.clipped;
    return a;
  });
  if (box.valid == 0 || !detail::BlockBitSet::fits(box.lo, box.hi)) {
    return std::nullopt;
  }
  stats.out_of_bounds += n - box.valid;
  stats.clipped += box.clipped;
  detail::BlockBitSet hits(box.lo, box.hi), cuts(box.lo, box.hi);
  parallelFor(threads, n, kPointGrain, [&](const tbb::blocked_range<std::size_t>& range) {
    // Neighbouring points of a depth image mostly share their end voxel: skip repeats.
    std::uint64_t previous = detail::kNoEnd;
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const std::uint64_t end = ends[i];
      if (end == detail::kNoEnd || end == previous) continue;
      previous = end;
      (end & kCutBit ? cuts : hits).insert(unpackVoxelIndex(end & ~kCutBit));
    }
  });
  const double res = 1.0 / inv_resolution;
  std::vector<RayEnd> rays;
  rays.reserve(hits.count() + cuts.count());
  hits.forEach([&](const VoxelIndex& v) { rays.push_back({voxelCentre(v, res), v, true, 0.0f}); });
  cuts.forEach([&](const VoxelIndex& v) { rays.push_back({voxelCentre(v, res), v, false, 0.0f}); });
  return rays;
}

/// The voxel box of all rays, widened by the uncertainty model's hit bands.
std::pair<VoxelIndex, VoxelIndex> rayBox(const std::vector<RayEnd>& rays, const VoxelIndex& origin_index, double extent,
                                         double inv_resolution) {
  VoxelIndex lo = origin_index, hi = origin_index;
  int band_voxels = 1;
  for (const RayEnd& r : rays) {
    lo = lo.cwiseMin(r.index);
    hi = hi.cwiseMax(r.index);
    band_voxels = std::max(band_voxels, 1 + int(std::ceil(extent * r.sigma * inv_resolution)));
  }
  return {lo.array() - band_voxels, hi.array() + band_voxels};
}

/// Sum and count of the per-ray log-odds updates of the uncertainty model's band voxels.
struct BandSum {
  double sum = 0;
  int count = 0;
};
using BandSums = std::unordered_map<std::uint64_t, BandSum>;

/// What the ray-casting pass needs to know of the map.
struct TraceContext {
  Eigen::Vector3d origin;
  VoxelIndex origin_index;
  double resolution, inv_resolution, extent;
  float hit, miss;
};

/// An uncertain range r ± σ: free up to r − band; within ±band the update blends from a miss to
/// a hit with the Gaussian weight of the voxel's distance to r.
void traceUncertainRay(const TraceContext& ctx, const RayEnd& ray, detail::VoxelUpdateSet& updates, BandSums& bands) {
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

/// Casts every ray on the map's threads; returns the band sums (empty for point hits).
BandSums traceRays(const TraceContext& ctx, const std::vector<RayEnd>& rays, int threads, detail::VoxelUpdateSet& updates) {
  tbb::enumerable_thread_specific<BandSums> bands;
  detail::BlockBitSet* free = updates.freeBitsCoveringTheBox();
  const std::function<void(const VoxelIndex&)> mark_listed = [&](const VoxelIndex& v) { updates.markFree(v); };
  // Walkers on several threads mark into bit sets of their own over the same box, united at the
  // end, when the box is small enough for a copy per thread to cost less than setting every new
  // bit with an atomic OR (a full barrier on x86).
  const int workers = threads > 0 ? threads : tbb::this_task_arena::max_concurrency();
  const bool own_bits = workers > 1 && free && free->dense() && free->denseWordCount() <= kMaxOwnBitWords;
  const detail::BitSetSharing sharing = own_bits || workers == 1 ? detail::BitSetSharing::exclusive : detail::BitSetSharing::shared;
  tbb::enumerable_thread_specific<std::optional<detail::BlockBitSet>> own;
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
    detail::BlockBitSet* target = free;
    if (own_bits) {
      std::optional<detail::BlockBitSet>& mine = own.local();
      if (!mine) mine.emplace(free->voxelMin(), free->voxelMax());
      target = &*mine;
    }
    detail::markVoxelWalks(walks.data(), walks.size(), target, mark_listed, sharing);
  });
  for (const std::optional<detail::BlockBitSet>& mine : own) free->unite(*mine);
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

}  // namespace

bool VoxelMap::insertScan(const Scan& scan, InsertStats* stats_out) {
  InsertStats stats;
  stats.points = scan.size();
  TraceContext c{scan.origin.cast<double>(), VoxelIndex::Zero(), options_.resolution, inv_resolution_,
                 options_.sigma_extent, hit_, miss_};
  if (!voxelIndexOf(scan.origin, inv_resolution_, c.origin_index)) {
    stats.out_of_bounds = scan.size();
    if (stats_out) *stats_out += stats;
    return false;
  }
  const bool uncertain = options_.sensor_model == SensorModel::range_uncertainty && scan.hasSigmas();
  std::optional<std::vector<RayEnd>> distinct;
  if (discretize_ && !uncertain) distinct = distinctRaysOf(scan, c.origin, options_, inv_resolution_, threads_, end_buffer_, stats);
  std::vector<RayEnd> rays;
  if (distinct) {
    rays = std::move(*distinct);
  } else {
    rays = raysOf(scan, c.origin, options_, inv_resolution_, uncertain, stats);
    if (discretize_) discretizeRays(rays, options_.resolution);
  }
  const auto [lo, hi] = rayBox(rays, c.origin_index, c.extent, inv_resolution_);
  detail::VoxelUpdateSet updates(lo, hi);
  const BandSums bands = traceRays(c, rays, threads_, updates);

  // Band voxels take their mean update, other occupied ones a plain hit.
  applyUpdates(updates, [&](const VoxelIndex& v) {
    if (bands.empty()) return hit_;
    const auto it = bands.find(packVoxelIndex(v));
    return it == bands.end() ? hit_ : static_cast<float>(it->second.sum / it->second.count);
  });
  if (colour_ && scan.hasColours()) fuseColours(scan);
  stats.free_updates = updates.freeCount();
  stats.occupied_updates = updates.occupiedCount();
  if (stats_out) *stats_out += stats;
  return stats.free_updates + stats.occupied_updates > 0;
}

void VoxelMap::fuseColours(const Scan& scan) {
  // Running mean over hits of each scan's mean colour in the voxel.
  std::unordered_map<std::uint64_t, std::pair<VoxelIndex, Eigen::Vector4d>> sums;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    VoxelIndex idx;
    if (!voxelIndexOf(scan.points[i], inv_resolution_, idx)) continue;
    const RGB8 c = scan.colours[i];
    auto& [index, sum] = sums.try_emplace(packVoxelIndex(idx), idx, Eigen::Vector4d::Zero()).first->second;
    sum += Eigen::Vector4d(c.r, c.g, c.b, 1.0);
  }
  for (const auto& [key, entry] : sums) {
    Voxel& v = touch(entry.first);
    if (!isOccupied(v)) continue;
    auto& colours = last_block_->colours;
    if (!colours) colours = std::make_unique<std::array<RGB8, kBlockVoxels>>();
    RGB8& colour = (*colours)[static_cast<std::size_t>(localOffset(entry.first))];
    const Eigen::Vector3d mean = entry.second.head<3>() / entry.second.w();
    const double n = std::max<double>(1, v.hit_count);
    const Eigen::Vector3d old(colour.r, colour.g, colour.b);
    const Eigen::Vector3d fused = (old * (n - 1) + mean) / n;
    colour = RGB8{std::uint8_t(std::lround(fused.x())), std::uint8_t(std::lround(fused.y())),
                  std::uint8_t(std::lround(fused.z()))};
  }
}

namespace {

/// The pixel whose square [i − ½, i + ½) holds image coordinate u; −1 off to the left or far out.
inline int nearestPixel(double u) {
  const double v = u + 0.5;
  if (!(v > -1.0 && v < 1e9)) return -1;
  return floorToInt(v);
}

/// The camera's view frustum in the sensor frame (+X forward, image left = +Y, up = +Z) as
/// half-spaces a·p + b ≥ 0: in front, within `reach` along X, and inside the image's four
/// edges (pixel squares included).
struct FrustumPlanes {
  std::array<Eigen::Vector3d, 6> a;
  std::array<double, 6> b;

  /// The z indices in [lo, hi] whose points p0 + z·step lie in all half-spaces, widened by one
  /// voxel on each side for rounding (the caller tests each voxel exactly). Empty: z0 > z1.
  std::pair<int, int> interval(const Eigen::Vector3d& p0, const Eigen::Vector3d& step, int lo, int hi) const {
    double z0 = lo, z1 = hi;
    for (std::size_t k = 0; k < a.size(); ++k) {
      const double g0 = a[k].dot(p0) + b[k], slope = a[k].dot(step);
      if (slope > 0) {
        z0 = std::max(z0, std::ceil(-g0 / slope) - 1);
      } else if (slope < 0) {
        z1 = std::min(z1, std::floor(-g0 / slope) + 1);
      } else if (g0 < 0) {
        return {1, 0};
      }
    }
    if (!(z0 <= z1)) return {1, 0};
    return {int(z0), int(z1)};
  }
};

FrustumPlanes frustumPlanes(const TCamera& cam, Eigen::Index cols, Eigen::Index rows, double reach) {
  const double W = double(cols), H = double(rows);
  FrustumPlanes f;
  f.a = {Eigen::Vector3d(1, 0, 0),
         Eigen::Vector3d(-1, 0, 0),
         Eigen::Vector3d(cam.cx + 0.5, -cam.fx, 0),       // column ≥ −½
         Eigen::Vector3d(W - 0.5 - cam.cx, cam.fx, 0),    // column < W − ½
         Eigen::Vector3d(cam.cy + 0.5, 0, -cam.fy),       // row ≥ −½
         Eigen::Vector3d(H - 0.5 - cam.cy, 0, cam.fy)};   // row < H − ½
  f.b = {0, reach, 0, 0, 0, 0};
  return f;
}

}  // namespace

bool VoxelMap::insertDepthImage(const RangeImage& depth, const TCamera& cam, bool range_is_depth,
                                const Pose3D& T_map_sensor, float sigma, InsertStats* stats_out) {
  checkProjectable(cam, depth.cols(), depth.rows());
  if (cam.hasDistortion()) {
    throw std::invalid_argument("VoxelMap::insertDepthImage: the camera must be undistorted");
  }
  InsertStats stats;
  // On the bit patterns, so that it vectorises (a float max reduction does not without
  // fast-math): a depth is valid when positive and finite, i.e. 0 < bits < those of +inf, and
  // such floats order as their bits do.
  std::int32_t max_bits = 0;
  std::size_t valid = 0;
  const float* d = depth.data();
  for (Eigen::Index i = 0; i < depth.size(); ++i) {
    std::int32_t bits;
    std::memcpy(&bits, d + i, sizeof bits);
    const bool ok = (bits > 0) & (bits < 0x7f800000);
    max_bits = std::max(max_bits, ok ? bits : 0);
    valid += ok;
  }
  float max_depth;
  std::memcpy(&max_depth, &max_bits, sizeof max_depth);
  stats.points = valid;
  if (max_depth == 0) return false;
  const double margin = std::max(0.5 * std::sqrt(3.0) * options_.resolution,
                                 options_.sensor_model == SensorModel::range_uncertainty ? options_.sigma_extent * sigma : 0.0);
  double reach = max_depth + margin;
  if (options_.max_range > 0) reach = std::min(reach, options_.max_range);

  // The frustum's box: the sensor and the four image corners at the farthest depth (in range
  // mode every point is nearer along +X than its range, so the same box encloses it).
  const double W = double(depth.cols()), H = double(depth.rows());
  Eigen::Vector3d lo = T_map_sensor.translation(), hi = lo;
  for (const auto& [c, r] : {std::pair{-0.5, -0.5}, {W - 0.5, -0.5}, {-0.5, H - 0.5}, {W - 0.5, H - 0.5}}) {
    const Eigen::Vector3d p = T_map_sensor.composePoint(reach * Eigen::Vector3d(1, (cam.cx - c) / cam.fx, (cam.cy - r) / cam.fy));
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  VoxelIndex ilo, ihi;
  if (!voxelIndexOf(lo, inv_resolution_, ilo) || !voxelIndexOf(hi, inv_resolution_, ihi)) {
    stats.out_of_bounds = stats.points;
    if (stats_out) *stats_out += stats;
    return false;
  }
  detail::VoxelUpdateSet updates(ilo, ihi);
  const Pose3D T_sensor_map = T_map_sensor.inverse();
  const Eigen::Matrix3d R = T_sensor_map.rotation();
  const Eigen::Vector3d t = T_sensor_map.translation();
  const FrustumPlanes frustum = frustumPlanes(cam, depth.cols(), depth.rows(), reach);
  // Along a column of voxels (x, y fixed) the sensor-frame centre moves linearly with z, so
  // the frustum cuts out one interval of z: only those voxels are projected.
  const Eigen::Vector3d step = R.col(2) * options_.resolution;
  const int nx = ihi.x() - ilo.x() + 1;
  parallelFor(threads_, std::size_t(nx), 1, [&](const tbb::blocked_range<std::size_t>& xs) {
    for (std::size_t xi = xs.begin(); xi != xs.end(); ++xi) {
      const int x = ilo.x() + int(xi);
      for (int y = ilo.y(); y <= ihi.y(); ++y) {
        const Eigen::Vector3d p0 = R * centreOf(VoxelIndex(x, y, 0)) + t;
        const auto [z0, z1] = frustum.interval(p0, step, ilo.z(), ihi.z());
        for (int z = z0; z <= z1; ++z) {
          const Eigen::Vector3d p = p0 + double(z) * step;
          if (p.x() <= 0) continue;
          const double inv_x = 1.0 / p.x();
          const int c = nearestPixel(cam.cx - cam.fx * p.y() * inv_x);
          const int r = nearestPixel(cam.cy - cam.fy * p.z() * inv_x);
          if (c < 0 || r < 0 || c >= depth.cols() || r >= depth.rows()) continue;
          const float D = depth(r, c);
          if (!(D > 0 && std::isfinite(D))) continue;
          const double zv = range_is_depth ? p.x() : p.norm();
          if (options_.max_range > 0 && zv > options_.max_range) continue;
          if (zv < D - margin) {
            updates.markFree(VoxelIndex(x, y, z));
          } else if (zv <= D + margin && (options_.max_range <= 0 || D <= options_.max_range)) {
            updates.markOccupied(VoxelIndex(x, y, z));
          }
        }
      }
    }
  });
  updates.finish();
  applyUpdates(updates, [&](const VoxelIndex&) { return hit_; });
  stats.free_updates = updates.freeCount();
  stats.occupied_updates = updates.occupiedCount();
  if (stats_out) *stats_out += stats;
  return stats.free_updates + stats.occupied_updates > 0;
}

const Voxel* VoxelMap::voxel(const VoxelIndex& index) const {
  const auto it = blocks_.find(blockKey(index));
  if (it == blocks_.end()) return nullptr;
  const Voxel& v = it->second->voxels[static_cast<std::size_t>(localOffset(index))];
  return v.known ? &v : nullptr;
}

std::optional<RGB8> VoxelMap::colourOf(const VoxelIndex& index) const {
  const auto it = blocks_.find(blockKey(index));
  if (it == blocks_.end() || !it->second->colours) return std::nullopt;
  const auto offset = static_cast<std::size_t>(localOffset(index));
  if (!it->second->voxels[offset].known) return std::nullopt;
  return (*it->second->colours)[offset];
}

std::optional<VoxelIndex> VoxelMap::indexOf(const Eigen::Vector3d& p) const {
  VoxelIndex idx;
  if (!voxelIndexOf(p, inv_resolution_, idx)) return std::nullopt;
  return idx;
}

Eigen::Vector3d VoxelMap::centreOf(const VoxelIndex& index) const {
  return voxelCentre(index, options_.resolution);
}

std::optional<double> VoxelMap::occupancyAt(const Eigen::Vector3d& p) const {
  const auto idx = indexOf(p);
  const Voxel* v = idx ? voxel(*idx) : nullptr;
  if (!v) return std::nullopt;
  return probability(v->log_odds);
}

Occupancy VoxelMap::stateAt(const Eigen::Vector3d& p) const {
  const auto idx = indexOf(p);
  const Voxel* v = idx ? voxel(*idx) : nullptr;
  if (!v) return Occupancy::unknown;
  return isOccupied(*v) ? Occupancy::occupied : Occupancy::free;
}

std::optional<Eigen::Vector3d> VoxelMap::castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                                 double max_range) const {
  const double length = max_range > 0 ? max_range : 1000 * options_.resolution;
  const Eigen::Vector3d end = origin + direction.normalized() * length;
  const auto io = indexOf(origin), ie = indexOf(end);
  if (!io || !ie) return std::nullopt;
  std::optional<Eigen::Vector3d> hit;
  walkVoxels(origin, end, options_.resolution, *io, *ie, [&](const VoxelIndex& v) {
    const Voxel* vox = voxel(v);
    if (vox && isOccupied(*vox)) {
      hit = centreOf(v);
      return false;
    }
    return true;
  });
  return hit;
}

void VoxelMap::forEachOccupiedInBox(const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                                    const std::function<void(const Eigen::Vector3d&, double, double)>& visit) const {
  forEachKnownVoxel([&](const VoxelIndex& idx, const Voxel& v) {
    if (!isOccupied(v)) return;
    const Eigen::Vector3d c = centreOf(idx);
    const double h = options_.resolution / 2;
    if ((c.array() + h < min.array()).any() || (c.array() - h > max.array()).any()) return;
    visit(c, options_.resolution, probability(v.log_odds));
  });
}

void VoxelMap::forEachKnownVoxel(const std::function<void(const VoxelIndex&, const Voxel&)>& visit) const {
  for (const auto& [key, block] : blocks_) {
    const VoxelIndex base = unpackVoxelIndex(key) * kBlockSize;
    for (int i = 0; i < kBlockVoxels; ++i) {
      const Voxel& v = block->voxels[static_cast<std::size_t>(i)];
      if (!v.known) continue;
      visit(base + detail::BlockBitSet::localVoxel(i), v);
    }
  }
}

void VoxelMap::forEachBlock(const std::function<void(const VoxelIndex&, const Block&)>& visit) const {
  for (const auto& [key, block] : blocks_) visit(unpackVoxelIndex(key) * kBlockSize, *block);
}

std::size_t VoxelMap::knownVoxelCount() const {
  std::size_t n = 0;
  for (const auto& [key, block] : blocks_) {
    n += static_cast<std::size_t>(std::count_if(block->voxels.begin(), block->voxels.end(), [](const Voxel& v) { return v.known; }));
  }
  return n;
}

std::size_t VoxelMap::memoryUsage() const {
  // Blocks and their colours, plus the hash map's buckets and nodes (key, pointer, next link).
  std::size_t colours = 0;
  for (const auto& [key, block] : blocks_) colours += block->colours ? sizeof(*block->colours) : 0;
  return blocks_.size() * (sizeof(Block) + sizeof(std::uint64_t) + 2 * sizeof(void*)) +
         blocks_.bucket_count() * sizeof(void*) + colours;
}

}  // namespace rangemap
