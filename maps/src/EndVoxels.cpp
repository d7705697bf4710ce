#include "EndVoxels.h"

#include "PackedVoxelIndex.h"

#include <rangemap/core/KernelLevel.h>

#include <algorithm>
#include <limits>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define RANGEMAP_HAVE_AVX2_KERNEL 1
#endif

namespace rangemap::detail {
namespace {

// voxelIndexOf's rule, per axis: the scaled coordinate must lie in [1 − 2^20, 2^20).
constexpr double kLimit = double(1 << 20);

EndVoxelBox packEndVoxelsScalar(const float* xyz, std::size_t n, double inv_resolution, std::uint64_t* ends,
                                EndVoxelBox box) {
  for (std::size_t i = 0; i < n; ++i) {
    VoxelIndex idx;
    if (!voxelIndexOf(Eigen::Vector3f(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]), inv_resolution, idx)) {
      ends[i] = kNoEnd;
      continue;
    }
    ends[i] = packVoxelIndex(idx);
    box.box.add(idx);
    ++box.valid;
  }
  return box;
}

#ifdef RANGEMAP_HAVE_AVX2_KERNEL
/// Four points per step: the same floor, range test and packing as the scalar loop, in AVX2.
[[gnu::target("avx2")]] EndVoxelBox packEndVoxelsAvx2(const float* xyz, std::size_t n, double inv_resolution,
                                                       std::uint64_t* ends, EndVoxelBox box) {
  const __m256d scale = _mm256_set1_pd(inv_resolution);
  const __m256d low = _mm256_set1_pd(1 - kLimit), high = _mm256_set1_pd(kLimit);
  const __m256i offset = _mm256_set1_epi64x(kPackOffset);
  const __m256i no_end = _mm256_set1_epi64x(static_cast<long long>(kNoEnd));
  __m128i lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = _mm_set1_epi32(box.box.lo[a]);
    hi[a] = _mm_set1_epi32(box.box.hi[a]);
  }
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    // x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3 → x, y, z of the four points.
    const __m128 a = _mm_loadu_ps(xyz + 3 * i), b = _mm_loadu_ps(xyz + 3 * i + 4), c = _mm_loadu_ps(xyz + 3 * i + 8);
    const __m128 xy_hi = _mm_shuffle_ps(b, c, _MM_SHUFFLE(2, 1, 3, 2));  // x2 y2 x3 y3
    const __m128 yz_lo = _mm_shuffle_ps(a, b, _MM_SHUFFLE(1, 0, 2, 1));  // y0 z0 y1 z1
    const __m128 x = _mm_shuffle_ps(a, xy_hi, _MM_SHUFFLE(2, 0, 3, 0));
    const __m128 y = _mm_shuffle_ps(yz_lo, xy_hi, _MM_SHUFFLE(3, 1, 2, 0));
    const __m128 z = _mm_shuffle_ps(yz_lo, c, _MM_SHUFFLE(3, 0, 3, 1));
    const __m128 axes[3] = {x, y, z};
    __m256d ok = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    __m128i idx[3];
    for (int k = 0; k < 3; ++k) {
      const __m256d v = _mm256_mul_pd(_mm256_cvtps_pd(axes[k]), scale);
      const __m256d in = _mm256_and_pd(_mm256_cmp_pd(v, low, _CMP_GE_OQ), _mm256_cmp_pd(v, high, _CMP_LT_OQ));
      ok = _mm256_and_pd(ok, in);
      idx[k] = _mm256_cvttpd_epi32(_mm256_floor_pd(_mm256_and_pd(v, in)));  // 0 where rejected
    }
    const int mask = _mm256_movemask_pd(ok);
    __m256i packed = _mm256_or_si256(
        _mm256_or_si256(_mm256_slli_epi64(_mm256_add_epi64(_mm256_cvtepi32_epi64(idx[2]), offset), 42),
                        _mm256_slli_epi64(_mm256_add_epi64(_mm256_cvtepi32_epi64(idx[1]), offset), 21)),
        _mm256_add_epi64(_mm256_cvtepi32_epi64(idx[0]), offset));
    packed = _mm256_blendv_epi8(no_end, packed, _mm256_castpd_si256(ok));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(ends + i), packed);
    const __m128i ok32 = _mm256_cvtpd_epi32(_mm256_and_pd(ok, _mm256_set1_pd(-1.0)));  // −1 or 0 per lane
    for (int k = 0; k < 3; ++k) {
      lo[k] = _mm_blendv_epi8(lo[k], _mm_min_epi32(lo[k], idx[k]), ok32);
      hi[k] = _mm_blendv_epi8(hi[k], _mm_max_epi32(hi[k], idx[k]), ok32);
    }
    box.valid += std::size_t(__builtin_popcount(unsigned(mask)));
  }
  for (int k = 0; k < 3; ++k) {
    alignas(16) int l[4], h[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(l), lo[k]);
    _mm_store_si128(reinterpret_cast<__m128i*>(h), hi[k]);
    box.box.lo[k] = std::min({l[0], l[1], l[2], l[3]});
    box.box.hi[k] = std::max({h[0], h[1], h[2], h[3]});
  }
  return packEndVoxelsScalar(xyz + 3 * i, n - i, inv_resolution, ends + i, box);
}

#endif

}  // namespace

EndVoxelBox packEndVoxels(const Eigen::Vector3f* points, std::size_t n, double inv_resolution, std::uint64_t* ends) {
  EndVoxelBox box;
  const float* xyz = points->data();
#ifdef RANGEMAP_HAVE_AVX2_KERNEL
  if (kernelsMayUse(KernelLevel::avx2)) return packEndVoxelsAvx2(xyz, n, inv_resolution, ends, box);
#endif
  return packEndVoxelsScalar(xyz, n, inv_resolution, ends, box);
}

}  // namespace rangemap::detail
