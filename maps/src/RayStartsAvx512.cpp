// OctoMap's keying and ray set-up for the AVX-512 walkers (RayKernelsAvx512.cpp), eight points a
// step: coordToKeyChecked and computeRayKeys' start in each lane, in the scalar code's precision
// and order (this file is compiled without floating-point contraction).
#include "RayKernelsAvx512.h"

#ifdef RANGEMAP_HAVE_AVX512_RAYS

#include <algorithm>
#include <cstdint>
#include <limits>

#include "QuietIntrinsicWarnings.h"

namespace rangemap::detail {

/// The coordinates of eight points (the 24 floats at xyz) as three vectors, x, y and z: two
/// contiguous loads and three permutes, cheaper than a gather per coordinate.
[[gnu::target("avx512f,avx512vl"), gnu::always_inline]] inline void loadEightPoints(const float* xyz, __m256 (&c)[3]) {
  // Coordinate a of point l is float 3l + a.
  const __m512i pick[3] = {_mm512_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21, 0, 0, 0, 0, 0, 0, 0, 0),
                           _mm512_setr_epi32(1, 4, 7, 10, 13, 16, 19, 22, 0, 0, 0, 0, 0, 0, 0, 0),
                           _mm512_setr_epi32(2, 5, 8, 11, 14, 17, 20, 23, 0, 0, 0, 0, 0, 0, 0, 0)};
  const __m512 first = _mm512_loadu_ps(xyz), rest = _mm512_maskz_loadu_ps(0x00FF, xyz + 16);
  for (int a = 0; a < 3; ++a) c[a] = _mm512_castps512_ps256(_mm512_permutex2var_ps(first, pick[a], rest));
}

/// keysOfPoints for eight points per step: coordToKeyChecked's operations in each lane (the float
/// coordinate as a double, times the factor, the range test, the floor), the keys packed as
/// packVoxelIndex packs them. This file is compiled without floating-point contraction.
[[gnu::target("avx512f,avx512vl")]] PointKeys keysOfPointsAvx512(const OctoMapKeying& keying, const Eigen::Vector3f* points,
                                                                 std::size_t n, std::uint64_t* keys) {
  const __m512d factor = _mm512_set1_pd(1.0 / keying.resolution());
  const __m512d key_low = _mm512_set1_pd(-OctoMapKeying::kTreeMaxVal), key_high = _mm512_set1_pd(OctoMapKeying::kTreeMaxVal);
  const __m256i key_offset = _mm256_set1_epi32(OctoMapKeying::kTreeMaxVal);
  const __m512i pack_offset = _mm512_set1_epi64(kPackOffset), no_key = _mm512_set1_epi64(static_cast<long long>(kNoPointKey));
  __m256i lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = _mm256_set1_epi32(std::numeric_limits<int>::max());
    hi[a] = _mm256_set1_epi32(std::numeric_limits<int>::min());
  }
  // Each lane's key beside the one before it: lane 0 takes the last lane of the previous eight.
  const __m512i before = _mm512_setr_epi64(7, 8, 9, 10, 11, 12, 13, 14);
  __m512i last = no_key;
  PointKeys found;
  std::size_t outside = 0, i = 0;
  for (; i + 8 <= n; i += 8) {
    __m256 p[3];
    loadEightPoints(points[i].data(), p);
    __mmask8 in = 0xFF;
    __m256i key[3];
    for (int a = 0; a < 3; ++a) {
      const __m512d v = _mm512_mul_pd(factor, _mm512_cvtps_pd(p[a]));
      in = __mmask8(in & _mm512_cmp_pd_mask(v, key_low, _CMP_GE_OQ) & _mm512_cmp_pd_mask(v, key_high, _CMP_LT_OQ));
      key[a] = _mm256_add_epi32(_mm512_cvttpd_epi32(_mm512_maskz_roundscale_pd(in, v, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC)),
                                key_offset);
    }
    __m512i packed = _mm512_setzero_si512();
    for (int a = 0; a < 3; ++a) {
      packed = _mm512_or_si512(packed, _mm512_sll_epi64(_mm512_add_epi64(_mm512_cvtepu32_epi64(key[a]), pack_offset),
                                                        _mm_cvtsi32_si128(21 * a)));
      lo[a] = _mm256_mask_min_epi32(lo[a], in, lo[a], key[a]);
      hi[a] = _mm256_mask_max_epi32(hi[a], in, hi[a], key[a]);
    }
    const __m512i keyed = _mm512_mask_mov_epi64(no_key, in, packed);
    const __mmask8 fresh = _mm512_mask_cmpneq_epu64_mask(in, keyed, _mm512_permutex2var_epi64(last, before, keyed));
    _mm512_mask_compressstoreu_epi64(keys + found.written, fresh, keyed);
    found.written += std::size_t(__builtin_popcount(fresh));
    last = keyed;
    outside += std::size_t(8 - __builtin_popcount(in));
  }
  found.outside = outside;
  for (int a = 0; a < 3; ++a) {
    alignas(32) int l[8], h[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(l), lo[a]);
    _mm256_store_si256(reinterpret_cast<__m256i*>(h), hi[a]);
    for (int k = 0; k < 8; ++k) {
      found.box.lo[a] = std::min(found.box.lo[a], l[k]);
      found.box.hi[a] = std::max(found.box.hi[a], h[k]);
    }
  }
  alignas(64) std::uint64_t lanes[8];
  _mm512_store_si512(lanes, last);
  std::uint64_t previous = lanes[7];
  for (; i < n; ++i) keyOfPointInRun(keying, points[i], previous, keys, found);
  return found;
}

/// startRay for eight rays per step (see startRays). Every operation is the scalar one's, in
/// the same precision and order: float direction, float squared norm, double square root cast
/// to float, float division, then double borders and distances. This file is compiled without
/// floating-point contraction, so no multiply-add is fused.
[[gnu::target("avx512f,avx512vl")]] RayStarts startRaysAvx512(const OctoMapKeying& keying, const octomap::point3d& origin,
                                                              const float* xyz, std::size_t n, OctoMapKeying::RayWalk* walks,
                                                              bool* traced, std::uint32_t* end_runs) {
  octomap::OcTreeKey origin_key;
  keying.coordToKeyChecked(origin, origin_key);
  const double res = keying.resolution(), factor = 1.0 / res;
  const __m512d scale = _mm512_set1_pd(factor);
  const __m512d key_low = _mm512_set1_pd(-OctoMapKeying::kTreeMaxVal), key_high = _mm512_set1_pd(OctoMapKeying::kTreeMaxVal);
  const __m256i key_offset = _mm256_set1_epi32(OctoMapKeying::kTreeMaxVal);
  const float half_up = static_cast<float>(1 * res * 0.5), half_down = static_cast<float>(-1 * res * 0.5);
  __m256 o[3];
  __m512d o_d[3], border_up[3], border_down[3];
  for (int a = 0; a < 3; ++a) {
    o[a] = _mm256_set1_ps(origin(a));
    o_d[a] = _mm512_set1_pd(double(origin(a)));
    const double centre = keying.keyToCoord(origin_key[a]);
    border_up[a] = _mm512_set1_pd(centre + double(half_up));
    border_down[a] = _mm512_set1_pd(centre + double(half_down));
  }
  const __m512d big = _mm512_set1_pd(std::numeric_limits<double>::max()), res_d = _mm512_set1_pd(res);
  const __m256 zero = _mm256_setzero_ps();
  const __m256 sign = _mm256_set1_ps(-0.0f);
  // OctoMapKeying::sureSteps in each lane, with the same operations.
  const __m512d margin_per_voxel = _mm512_set1_pd(1e-5), one = _mm512_set1_pd(1.0);
  __m256i origin_keys[3];
  for (int a = 0; a < 3; ++a) origin_keys[a] = _mm256_set1_epi32(origin_key[a]);
  auto sureSteps = [&](__mmask8 in, const __m512d (&inside)[3], const __m256i (&key)[3], __m256 length)
                       __attribute__((target("avx512f,avx512vl"))) {
    const __m512d margin = _mm512_mul_pd(margin_per_voxel, _mm512_add_pd(_mm512_mul_pd(_mm512_cvtps_pd(length), scale), one));
    const __m512d beyond = _mm512_sub_pd(one, margin);
    __mmask8 sure = in;
    __m256i steps = _mm256_setzero_si256();
    for (int a = 0; a < 3; ++a) {
      sure = __mmask8(sure & _mm512_cmp_pd_mask(inside[a], margin, _CMP_GT_OQ) & _mm512_cmp_pd_mask(inside[a], beyond, _CMP_LT_OQ));
      steps = _mm256_add_epi32(steps, _mm256_abs_epi32(_mm256_sub_epi32(key[a], origin_keys[a])));
    }
    return _mm256_maskz_mov_epi32(sure, steps);
  };
  // Each lane's end key beside the one before it: lane 0 takes the last lane of the previous
  // eight (at first a key no ray has).
  const __m256i before = _mm256_setr_epi32(7, 8, 9, 10, 11, 12, 13, 14);
  __m256i last_keys[3] = {_mm256_set1_epi32(-1), _mm256_set1_epi32(-1), _mm256_set1_epi32(-1)};
  const __m256i lane_index = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  RayStarts found;
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const float* base = xyz + 3 * i;
    // A scan's ends are read once, from beyond the caches: fetched ~1 KB ahead (96 bytes a step;
    // an address, not a pointer, past the last end: a prefetch never faults).
    const std::uintptr_t ahead = reinterpret_cast<std::uintptr_t>(base) + 1024;
    _mm_prefetch(reinterpret_cast<const char*>(ahead), _MM_HINT_T0);
    _mm_prefetch(reinterpret_cast<const char*>(ahead + 64), _MM_HINT_T0);
    __m256 e[3], d[3];
    loadEightPoints(base, e);
    __mmask8 in = 0xFF;
    __m256i key[3];
    __m512d inside[3];  // where each end lies in its voxel, in voxels from its lower border
    for (int a = 0; a < 3; ++a) {
      const __m512d v = _mm512_mul_pd(scale, _mm512_cvtps_pd(e[a]));
      in = __mmask8(in & _mm512_cmp_pd_mask(v, key_low, _CMP_GE_OQ) & _mm512_cmp_pd_mask(v, key_high, _CMP_LT_OQ));
      const __m512d floor = _mm512_maskz_roundscale_pd(in, v, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
      key[a] = _mm256_add_epi32(_mm512_cvttpd_epi32(floor), key_offset);
      inside[a] = _mm512_sub_pd(v, floor);
      d[a] = _mm256_sub_ps(e[a], o[a]);
    }
    for (int a = 0; a < 3; ++a) key[a] = _mm256_mask_mov_epi32(origin_keys[a], in, key[a]);  // untraced: no step
    const __m256 norm_sq = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(d[0], d[0]), _mm256_mul_ps(d[1], d[1])), _mm256_mul_ps(d[2], d[2]));
    const __m256 length = _mm512_cvtpd_ps(_mm512_sqrt_pd(_mm512_cvtps_pd(norm_sq)));
    alignas(64) double t_max[3][8], t_delta[3][8];
    alignas(32) int keys[3][8], steps[3][8], sure_steps[8];
    alignas(32) float lengths[8];
    _mm256_store_ps(lengths, length);
    _mm256_store_si256(reinterpret_cast<__m256i*>(sure_steps), sureSteps(in, inside, key, length));
    __mmask8 new_end = 0;
    for (int a = 0; a < 3; ++a) {
      new_end = __mmask8(new_end | _mm256_cmpneq_epi32_mask(key[a], _mm256_permutex2var_epi32(last_keys[a], before, key[a])));
      last_keys[a] = key[a];
    }
    new_end = __mmask8(new_end & in);
    _mm256_mask_compressstoreu_epi32(end_runs + found.end_runs, new_end, _mm256_add_epi32(lane_index, _mm256_set1_epi32(int(i))));
    found.end_runs += std::size_t(__builtin_popcount(new_end));
    found.untraced += std::size_t(8 - __builtin_popcount(in));
    for (int a = 0; a < 3; ++a) {
      const __m256 dir = _mm256_div_ps(d[a], length);
      const __mmask8 up = _mm256_cmp_ps_mask(dir, zero, _CMP_GT_OQ), down = _mm256_cmp_ps_mask(dir, zero, _CMP_LT_OQ);
      const __m512d dir_d = _mm512_cvtps_pd(dir);
      const __m512d border = _mm512_mask_blend_pd(up, border_down[a], border_up[a]);
      const __m512d tm = _mm512_div_pd(_mm512_sub_pd(border, o_d[a]), dir_d);
      const __m512d td = _mm512_div_pd(res_d, _mm512_cvtps_pd(_mm256_andnot_ps(sign, dir)));
      const __mmask8 moving = __mmask8(up | down);
      _mm512_store_pd(t_max[a], _mm512_mask_blend_pd(moving, big, tm));
      _mm512_store_pd(t_delta[a], _mm512_mask_blend_pd(moving, big, td));
      _mm256_store_si256(reinterpret_cast<__m256i*>(keys[a]), key[a]);
      _mm256_store_si256(reinterpret_cast<__m256i*>(steps[a]),
                         _mm256_mask_mov_epi32(_mm256_maskz_mov_epi32(down, _mm256_set1_epi32(-1)), up, _mm256_set1_epi32(1)));
    }
    for (int l = 0; l < 8; ++l) {
      traced[i + std::size_t(l)] = (in >> l) & 1;
      OctoMapKeying::RayWalk& w = walks[i + std::size_t(l)];
      w.current = origin_key;
      for (int a = 0; a < 3; ++a) {
        w.end[a] = static_cast<octomap::key_type>(keys[a][l]);
        w.step[a] = steps[a][l];
        w.t_max[a] = t_max[a][l];
        w.t_delta[a] = t_delta[a][l];
      }
      w.length = lengths[l];
      w.steps = std::uint32_t(sure_steps[l]);
    }
  }
  for (; i < n; ++i) startRayOf(keying, origin, xyz, i, walks, traced, end_runs, found);
  return found;
}

}  // namespace rangemap::detail

#endif
