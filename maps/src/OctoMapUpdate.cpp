#include "OctoMapUpdate.h"

#include <rangemap/core/KeyBox.h>
#include "PackedVoxelIndex.h"
#include "RayKernels.h"
#include "ThreadArena.h"
#include "ThreadBits.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <functional>
#include <limits>
#include <memory>
#include <optional>

namespace rangemap::detail {
namespace {

constexpr std::size_t kOctoMapRayGrain = 512;  // rays per task

/// One ray of the scan: where it ends (cut at max range or not), whether that end is a hit, and
/// whether it is cast at all (its point lies inside the key range).
struct Ray {
  octomap::point3d end;
  bool hit;
  bool valid;
};

constexpr std::size_t kEndPointGrain = 16384;

/// The end points' keys, packed (keysOfPoints: each run of one key once), the box of the keys,
/// and how many points had none; in parallel over fixed chunks of points, so the result is the
/// same for any thread count. Chunk c's keys are keys[c · kEndPointGrain, + written[c]).
struct EndKeys {
  std::vector<std::uint64_t> keys;
  std::vector<std::size_t> written;
  KeyBox box;
  std::size_t outside = 0;

  EndKeys(const OctoMapKeying& keying, const Scan& scan) : keys(scan.size()) {
    const std::size_t chunks = (scan.size() + kEndPointGrain - 1) / kEndPointGrain;
    std::vector<PointKeys> found(chunks);
    tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
      const std::size_t begin = c * kEndPointGrain, end = std::min(scan.size(), begin + kEndPointGrain);
      found[c] = keysOfPoints(keying, scan.points.data() + begin, end - begin, keys.data() + begin);
    });
    for (const PointKeys& f : found) box.add(f.box), outside += f.outside, written.push_back(f.written);
  }
  /// visit(key) for every key written, chunk by chunk.
  template <class Visit>
  void forEachInChunk(std::size_t c, Visit&& visit) const {
    for (std::size_t i = 0; i < written[c]; ++i) visit(keys[c * kEndPointGrain + i]);
  }
};

/// End points as OctoMap's computeDiscreteUpdate makes them: one per distinct voxel, at the
/// voxel centre. The order differs from OctoMap's, which does not change the resulting sets.
std::vector<octomap::point3d> discreteEndPoints(const OctoMapKeying& keying, const Scan& scan, InsertStats& stats) {
  const EndKeys ends(keying, scan);
  stats.out_of_bounds += ends.outside;
  std::vector<octomap::point3d> out;
  auto add = [&](const VoxelIndex& v) { out.push_back(keying.keyToCoord(keyOfVoxelIndex(v))); };
  // Distinct end voxels: in bits when the box allows (marked in parallel), else by sorting.
  if (ends.outside < ends.keys.size() && BlockBitSet::fits(ends.box.lo, ends.box.hi)) {
    BlockBitSet distinct(ends.box.lo, ends.box.hi);
    tbb::parallel_for(std::size_t{0}, ends.written.size(), [&](std::size_t c) {
      ends.forEachInChunk(c, [&](std::uint64_t k) { distinct.insert(unpackVoxelIndex(k)); });
    });
    distinct.forEach(add);
  } else {
    std::vector<std::uint64_t> packed;
    packed.reserve(ends.keys.size() - ends.outside);
    for (std::size_t c = 0; c < ends.written.size(); ++c) ends.forEachInChunk(c, [&](std::uint64_t k) { packed.push_back(k); });
    std::sort(packed.begin(), packed.end());
    packed.erase(std::unique(packed.begin(), packed.end()), packed.end());
    for (std::uint64_t k : packed) add(unpackVoxelIndex(k));
  }
  return out;
}

/// The key box of the ray ends and what was counted on the way, per thread.
struct RayBox {
  KeyBox keys;
  std::size_t out_of_bounds = 0, clipped = 0;

  void add(const RayBox& other) {
    keys.add(other.keys);
    out_of_bounds += other.out_of_bounds;
    clipped += other.clipped;
  }
};

/// The ray to end point p, cut at max range as OctoMap's computeUpdate cuts it (not cast when p
/// lies outside the key range), and the key of where it ends when that is in the key range.
struct RayTo {
  octomap::OcTreeKey end_key;
  Ray ray;
  bool end_key_valid = false;
  bool clipped = false;

  RayTo(const octomap::point3d& p, const OctoMapKeying& keying, const octomap::point3d& origin, double max_range)
      : ray{p, true, keying.coordToKeyChecked(p, end_key)}, end_key_valid(ray.valid) {
    if (!ray.valid || max_range < 0.0 || (p - origin).norm() <= max_range) return;
    ray.end = origin + (p - origin).normalized() * static_cast<float>(max_range);
    ray.hit = false;
    clipped = true;
    end_key_valid = keying.coordToKeyChecked(ray.end, end_key);
  }
};

/// The key box of the ends of the rays to end_at(0..n−1) and their counts, in parallel. The rays
/// themselves are not kept: the tracing pass makes each again from its end point (cheaper than
/// writing and reading back megabytes of them).
template <class EndAt>
void rayBoxOf(std::size_t n, EndAt&& end_at, const OctoMapKeying& keying, const octomap::point3d& origin,
              double max_range, RayBox& box) {
  tbb::enumerable_thread_specific<RayBox> boxes;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& range) {
    RayBox local;
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const RayTo r(end_at(i), keying, origin, max_range);
      if (!r.ray.valid) {
        ++local.out_of_bounds;
        continue;
      }
      local.clipped += r.clipped;
      if (r.end_key_valid) local.keys.add(voxelIndexOfKey(r.end_key));
    }
    boxes.local().add(local);
  });
  for (const RayBox& b : boxes) box.add(b);
}

/// The key box of the ends of n uncut rays (no max range) when every end is in the key range:
/// the keys of the ends' coordinate extremes, since a key never decreases as its coordinate
/// grows. Nothing when an extreme is out of range (then some point may be; rayBoxOf counts them).
/// Cheaper than keying every point: a min and a max per coordinate.
template <class EndAt>
std::optional<KeyBox> uncutRayBox(std::size_t n, EndAt&& end_at, const OctoMapKeying& keying) {
  struct Extremes {
    octomap::point3d lo{std::numeric_limits<float>::max(), std::numeric_limits<float>::max(), std::numeric_limits<float>::max()};
    octomap::point3d hi{-std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(), -std::numeric_limits<float>::max()};
  };
  tbb::enumerable_thread_specific<Extremes> parts;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16384), [&](const tbb::blocked_range<std::size_t>& range) {
    Extremes local = parts.local();
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const octomap::point3d p = end_at(i);
      for (int a = 0; a < 3; ++a) {
        local.lo(a) = std::min(local.lo(a), p(a));
        local.hi(a) = std::max(local.hi(a), p(a));
      }
    }
    parts.local() = local;
  });
  Extremes all;
  for (const Extremes& e : parts) {
    for (int a = 0; a < 3; ++a) {
      all.lo(a) = std::min(all.lo(a), e.lo(a));
      all.hi(a) = std::max(all.hi(a), e.hi(a));
    }
  }
  octomap::OcTreeKey lo, hi;
  if (n == 0 || !keying.coordToKeyChecked(all.lo, lo) || !keying.coordToKeyChecked(all.hi, hi)) return std::nullopt;
  return KeyBox{voxelIndexOfKey(lo), voxelIndexOfKey(hi)};
}

/// The end points of a scan's rays: the scan's own, or OctoMap's discrete ones.
struct RayEnds {
  const Scan& scan;
  std::vector<octomap::point3d> discrete;
  bool discretize;
  std::size_t size() const { return discretize ? discrete.size() : scan.points.size(); }
  /// visit(p) with a pointer to end `from` and those after it, where they lie.
  template <class Visit>
  void visitFrom(std::size_t from, Visit&& visit) const {
    if (discretize) {
      visit(discrete.data() + from);
    } else {
      visit(scan.points.data() + from);
    }
  }
  octomap::point3d operator()(std::size_t i) const {
    if (discretize) return discrete[i];
    const Eigen::Vector3f& p = scan.points[i];
    return octomap::point3d(p.x(), p.y(), p.z());
  }
};

/// The ends of a scan's free rays (Scan::free_ends), as RayEnds gives the ends of its points.
struct FreeRayEnds {
  const Scan& scan;
  std::size_t size() const { return scan.free_ends.size(); }
  template <class Visit>
  void visitFrom(std::size_t from, Visit&& visit) const {
    visit(scan.free_ends.data() + from);
  }
  octomap::point3d operator()(std::size_t i) const {
    const Eigen::Vector3f& p = scan.free_ends[i];
    return octomap::point3d(p.x(), p.y(), p.z());
  }
};

/// Step 1, the key box: the origin and every ray end (cut at max range), with the counts of
/// rays out of bounds and cut. Sets every_ray_uncut when no ray is cut and every end is in the
/// key range, so tracing may skip the per-ray checks.
RayBox keyBoxOf(const OctoMapKeying& keying, const RayEnds& ends, const octomap::point3d& origin,
                const octomap::OcTreeKey& origin_key, double max_range, int threads, bool& every_ray_uncut) {
  RayBox box;
  box.keys = KeyBox::around(voxelIndexOfKey(origin_key));
  every_ray_uncut = false;
  inThreadArena(threads, [&] {
    if (max_range < 0.0) {
      if (const std::optional<KeyBox> uncut = uncutRayBox(ends.size(), ends, keying)) {
        box.keys.add(*uncut);
        every_ray_uncut = true;
        return;
      }
    }
    rayBoxOf(ends.size(), ends, keying, origin, max_range, box);
  });
  return box;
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
  RayEnds ends{scan, {}, discretize};
  if (discretize) inThreadArena(threads, [&] { ends.discrete = discreteEndPoints(keying, scan, stats_); });
  bool every_ray_uncut = false;
  RayBox box = keyBoxOf(keying, ends, origin, origin_key, max_range, threads, every_ray_uncut);
  const FreeRayEnds free_ends{scan};
  if (free_ends.size() > 0) inThreadArena(threads, [&] { rayBoxOf(free_ends.size(), free_ends, keying, origin, max_range, box); });
  stats_.out_of_bounds += box.out_of_bounds;
  stats_.clipped += box.clipped;
  // The updates live in bits over the key box, widened by 2 voxels for DDA rounding.
  const KeyBox key_range{VoxelIndex::Zero(), VoxelIndex::Constant(65535)};
  key_box_ = box.keys.widened(2).clampedTo(key_range);
  voxels_.emplace(key_box_.lo, key_box_.hi);
  trace(keying, ends, origin, max_range, every_ray_uncut, threads, true);
  // Free rays are one more set of rays whose ends are no hits, as if each were cut at max range.
  if (free_ends.size() > 0) trace(keying, free_ends, origin, max_range, false, threads, false);
  voxels_->finish();
  stats_.free_updates = voxels_->freeCount();
  stats_.occupied_updates = voxels_->occupiedCount();
}

template <class Ends>
void OctoMapScanUpdate::trace(const OctoMapKeying& keying, const Ends& end_at, const octomap::point3d& origin,
                              double max_range, bool every_ray_uncut, int threads, bool ends_are_hits) {
  std::atomic<std::size_t> out_of_bounds{0};
  const std::function<void(const octomap::OcTreeKey&)> mark_listed = [&](const octomap::OcTreeKey& k) {
    voxels_->markFree(voxelIndexOfKey(k));
  };
  FreeVoxelMarks marks(voxels_->freeBitsCoveringTheBox(), threads);
  auto trace_range = [&](const tbb::blocked_range<std::size_t>& range) {
    // The origin's key is valid, so a ray is traced exactly when its end's key is: then a hit
    // marks that key occupied; an untraced ray is counted out of bounds.
    std::size_t missed = 0;
    const FreeVoxelMarks::Local free = marks.local();
    if (every_ray_uncut && ends_are_hits) {
      // Every ray is traced to its end, a hit: the ends are read where they lie.
      end_at.visitFrom(range.begin(), [&](const auto* ends) {
        missed = markRays(keying, origin, ends, range.size(), nullptr, free, mark_listed);
      });
    } else {
      std::vector<octomap::point3d> ends;
      std::vector<char> hits;
      ends.reserve(range.size());
      hits.reserve(range.size());
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        const Ray ray = RayTo(end_at(i), keying, origin, max_range).ray;
        if (!ray.valid) continue;
        ends.push_back(ray.end);
        hits.push_back(ray.hit && ends_are_hits);
      }
      missed = markRays(keying, origin, ends.data(), ends.size(), hits.data(), free, mark_listed);
    }
    if (missed) out_of_bounds.fetch_add(missed, std::memory_order_relaxed);
  };
  inThreadArena(threads, [&] { tbb::parallel_for(tbb::blocked_range<std::size_t>(0, end_at.size(), kOctoMapRayGrain), trace_range); });
  marks.unite();
  stats_.out_of_bounds += out_of_bounds.load();
}

template <class Point>
std::size_t OctoMapScanUpdate::markRays(const OctoMapKeying& keying, const octomap::point3d& origin, const Point* ends,
                                        std::size_t n, const char* hits, const FreeVoxelMarks::Local& free,
                                        const std::function<void(const octomap::OcTreeKey&)>& outside) {
  // Each thread's walks of its last batch, kept for the next: a fresh buffer per batch was
  // written twice (initialised, then started).
  thread_local std::vector<OctoMapKeying::RayWalk> walks;
  thread_local std::vector<std::uint32_t> end_runs;
  thread_local std::unique_ptr<bool[]> traced;
  thread_local std::size_t traced_room = 0;
  walks.resize(n);
  end_runs.resize(n);
  if (traced_room < n) {
    traced.reset(new bool[n]);
    traced_room = n;
  }
  const RayStarts found = startRays(keying, origin, ends, n, walks.data(), traced.get(), end_runs.data());
  if (!hits) {
    // Neighbouring pixels mostly end in the same voxel: it is marked occupied once per run.
    for (std::size_t r = 0; r < found.end_runs; ++r) voxels_->markOccupied(voxelIndexOfKey(walks[end_runs[r]].end));
  } else {
    std::optional<octomap::OcTreeKey> last_hit;
    for (std::size_t i = 0; i < n; ++i) {
      if (!traced[i] || !hits[i] || last_hit == walks[i].end) continue;
      voxels_->markOccupied(voxelIndexOfKey(walks[i].end));
      last_hit = walks[i].end;
    }
  }
  markRayKeys(walks.data(), n, free.free, outside, free.sharing, free.linear);  // untraced rays' walks have no step
  return found.untraced;
}

}  // namespace rangemap::detail
