#include "DistinctEnds.h"

#include "Capacity.h"

#include "BlockBitSet.h"
#include "EndVoxels.h"
#include "PackedVoxelIndex.h"
#include "ThreadArena.h"

#include <rangemap/core/KernelLevel.h>

#include <tbb/blocked_range.h>

#include <cmath>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define RANGEMAP_HAVE_AVX512_END_RUN 1
#endif
#include "QuietIntrinsicWarnings.h"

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

/// packEndRun's steps one point at a time, in order: its end voxel, cut at max range, appended
/// unless it repeats the last one kept (`previous`, kNoEnd before the first).
void packEndPoint(const Eigen::Vector3f& point, const Eigen::Vector3d& origin, double max_range_m, double inv_resolution,
                  std::uint64_t* out, std::uint64_t& previous, EndBox& run, std::size_t& kept) {
  RayEnd ray;
  if (!rayEndOf(point, origin, max_range_m, inv_resolution, ray)) return;
  VoxelIndex own = ray.index;  // the point's own voxel, unless its ray is cut short of it
  if (!ray.hit) voxelIndexOf(point, inv_resolution, own);
  run.box.add(own);
  ++run.valid;
  std::uint64_t end = packVoxelIndex(ray.index);
  if (!ray.hit) {
    end |= kCutBit;
    run.box.add(ray.index);
    ++run.clipped;
  }
  if (end != previous) out[kept++] = end;
  previous = end;
}

#ifdef RANGEMAP_HAVE_AVX512_END_RUN
/// Eight points' coordinates, axis by axis, in double lanes (24 floats loaded once).
struct EightPoints {
  __m512d axis[3];
};

[[gnu::target("avx512f,avx512vl")]] inline EightPoints eightPoints(const float* xyz) {
  const __m512 a = _mm512_loadu_ps(xyz), b = _mm512_castps256_ps512(_mm256_loadu_ps(xyz + 16));
  EightPoints p;
  for (int k = 0; k < 3; ++k) {
    const __m512i lanes = _mm512_setr_epi32(k, k + 3, k + 6, k + 9, k + 12, k + 15, k + 18, k + 21, 0, 0, 0, 0, 0, 0, 0, 0);
    p.axis[k] = _mm512_cvtps_pd(_mm512_castps512_ps256(_mm512_permutex2var_ps(a, lanes, b)));
  }
  return p;
}

/// Eight points' packed end voxels (kNoEnd where voxelIndexOf rejects one) and the mask of those
/// it takes, with the voxel indices for the box: voxelIndexOf's rule in double lanes.
struct EightEnds {
  __m512i keys;
  __mmask8 valid;
  __m256i index[3];
};

[[gnu::target("avx512f,avx512vl")]] inline EightEnds eightEnds(const EightPoints& p, __m512d scale) {
  constexpr double kIndexLimit = double(1 << 20);  // voxelIndexOf's range
  EightEnds e;
  e.valid = 0xFF;
  __m512i packed = _mm512_setzero_si512();
  for (int k = 0; k < 3; ++k) {
    const __m512d v = _mm512_mul_pd(p.axis[k], scale);
    const __mmask8 in = _mm512_cmp_pd_mask(v, _mm512_set1_pd(1 - kIndexLimit), _CMP_GE_OQ) &
                        _mm512_cmp_pd_mask(v, _mm512_set1_pd(kIndexLimit), _CMP_LT_OQ);
    e.valid &= in;
    e.index[k] = _mm512_cvttpd_epi32(_mm512_maskz_roundscale_pd(in, v, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC));
    const __m512i biased = _mm512_add_epi64(_mm512_cvtepi32_epi64(e.index[k]), _mm512_set1_epi64(kPackOffset));
    packed = _mm512_or_si512(packed, _mm512_sll_epi64(biased, _mm_cvtsi32_si128(21 * k)));
  }
  e.keys = _mm512_mask_mov_epi64(_mm512_set1_epi64(static_cast<long long>(kNoEnd)), e.valid, packed);
  return e;
}

/// Whether any of the eight points may lie beyond max range (squared ranges in double lanes, with
/// a margin: the exact test is the scalar one, on the candidates only).
[[gnu::target("avx512f,avx512vl")]] inline __mmask8 mayBeCut(const EightPoints& p, const Eigen::Vector3d& origin, double limit) {
  __m512d squared = _mm512_setzero_pd();
  for (int k = 0; k < 3; ++k) {
    const __m512d d = _mm512_sub_pd(p.axis[k], _mm512_set1_pd(origin[k]));
    squared = _mm512_add_pd(squared, _mm512_mul_pd(d, d));
  }
  return _mm512_cmp_pd_mask(squared, _mm512_set1_pd(limit * (1 - 1e-9)), _CMP_GT_OQ);
}

[[gnu::target("avx512f")]] inline std::uint64_t lastLane(__m512i v) {
  return static_cast<std::uint64_t>(_mm_extract_epi64(_mm512_extracti32x4_epi32(v, 3), 1));
}

/// packEndRun eight points a step (AVX-512 F and VL, within KernelLevel::avx512): ends, box and
/// counts as the scalar steps give them, repeats of the lane before dropped; groups with a point
/// that may be beyond max range go through the scalar steps.
[[gnu::target("avx512f,avx512vl")]] EndBox packEndRunAvx512(const Eigen::Vector3f* points, std::size_t count,
                                                                      const Eigen::Vector3d& origin, double max_range_m,
                                                                      double inv_resolution, std::uint64_t* out) {
  EndBox run;
  const __m512d scale = _mm512_set1_pd(inv_resolution);
  __m256i lo[3], hi[3];
  for (int k = 0; k < 3; ++k) lo[k] = _mm256_set1_epi32(run.box.lo[k]), hi[k] = _mm256_set1_epi32(run.box.hi[k]);
  std::size_t kept = 0, i = 0;
  // Each lane is compared with the lane before it, valid or not (a repeat kept after a point
  // outside the range only costs a bit set twice); lane 0 with the last lane of the group before.
  __m512i last = _mm512_set1_epi64(static_cast<long long>(kNoEnd));
  const __m512i before = _mm512_setr_epi64(7, 8, 9, 10, 11, 12, 13, 14);
  for (; i + 8 <= count; i += 8) {
    const EightPoints p = eightPoints(points[i].data());
    if (max_range_m >= 0 && mayBeCut(p, origin, max_range_m * max_range_m)) {
      std::uint64_t previous = lastLane(last);
      for (std::size_t j = i; j != i + 8; ++j) packEndPoint(points[j], origin, max_range_m, inv_resolution, out, previous, run, kept);
      last = _mm512_set1_epi64(static_cast<long long>(previous));
      continue;
    }
    const EightEnds e = eightEnds(p, scale);
    const __mmask8 fresh = e.valid & _mm512_cmpneq_epi64_mask(e.keys, _mm512_permutex2var_epi64(last, before, e.keys));
    // Compressed in a register and stored whole (kept ≤ i: the eight slots are the run's own):
    // a compressing store to memory is microcoded on some cores.
    _mm512_storeu_si512(out + kept, _mm512_maskz_compress_epi64(fresh, e.keys));
    kept += std::size_t(__builtin_popcount(fresh));
    for (int k = 0; k < 3; ++k) {
      lo[k] = _mm256_mask_min_epi32(lo[k], e.valid, lo[k], e.index[k]);
      hi[k] = _mm256_mask_max_epi32(hi[k], e.valid, hi[k], e.index[k]);
    }
    run.valid += std::size_t(__builtin_popcount(e.valid));
    last = e.keys;
  }
  for (int k = 0; k < 3; ++k) {
    run.box.lo[k] = std::min(run.box.lo[k], _mm512_mask_reduce_min_epi32(0xFF, _mm512_castsi256_si512(lo[k])));
    run.box.hi[k] = std::max(run.box.hi[k], _mm512_mask_reduce_max_epi32(0xFF, _mm512_castsi256_si512(hi[k])));
  }
  std::uint64_t previous = lastLane(last);
  for (; i != count; ++i) packEndPoint(points[i], origin, max_range_m, inv_resolution, out, previous, run, kept);
  run.runs.push_back({0, kept});
  return run;
}
#endif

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
#ifdef RANGEMAP_HAVE_AVX512_END_RUN
  if (kernelsMayUse(KernelLevel::avx512)) {
    EndBox run = packEndRunAvx512(points, count, origin, max_range_m, inv_resolution, out);
    run.runs.front().begin = at;
    return run;
  }
#endif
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
  reserveGrowing(out.keys, hits.count() + cuts.count());
  hits.forEach([&](const VoxelIndex& v) { out.keys.push_back(packVoxelIndex(v)); });
  out.hits = out.keys.size();
  cuts.forEach([&](const VoxelIndex& v) { out.keys.push_back(packVoxelIndex(v)); });
  return true;
}

void raysOfDistinctEnds(const std::vector<std::uint64_t>& keys, std::size_t hits, double resolution, std::vector<RayEnd>& rays) {
  rays.clear();
  reserveGrowing(rays, keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const VoxelIndex v = unpackVoxelIndex(keys[i]);
    rays.push_back({voxelCentre(v, resolution), v, i < hits, 0.0f});
  }
}

}  // namespace rangemap::detail
