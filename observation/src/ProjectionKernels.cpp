#include "ProjectionKernels.h"

#include <immintrin.h>

#include <bit>
#include <cstdint>
#include <limits>

namespace rangemap::detail {
namespace {

inline bool isValidRange(float d) { return d > 0.0f && d < std::numeric_limits<float>::infinity(); }

}  // namespace

std::size_t projectLutScalar(const LutKernelInput& in, const PointArrays& out) {
  std::size_t n = 0;
  const float* R = in.R;
  const float* t = in.t;
  for (int r = 0; r < in.height; ++r) {
    const std::size_t row_start = static_cast<std::size_t>(r) * static_cast<std::size_t>(in.width);
    for (int c = 0; c < in.width; ++c) {
      const std::size_t i = row_start + static_cast<std::size_t>(c);
      const float d = in.range[i];
      if (!isValidRange(d)) continue;
      float px = in.kx ? d * in.kx[i] : d;
      float py = d * (in.ky_col ? in.ky_col[c] : in.ky[i]);
      float pz = d * (in.kz_row ? in.kz_row[r] : in.kz[i]);
      if (R) {
        const float wx = R[0] * px + R[1] * py + R[2] * pz + t[0];
        const float wy = R[3] * px + R[4] * py + R[5] * pz + t[1];
        const float wz = R[6] * px + R[7] * py + R[8] * pz + t[2];
        px = wx, py = wy, pz = wz;
      }
      if (out.xyz) {
        out.xyz[3 * n] = px, out.xyz[3 * n + 1] = py, out.xyz[3 * n + 2] = pz;
      } else {
        out.x[n] = px, out.y[n] = py, out.z[n] = pz;
      }
      if (out.col) {
        out.col[n] = static_cast<std::uint16_t>(c);
        out.row[n] = static_cast<std::uint16_t>(r);
      }
      ++n;
    }
  }
  return n;
}

#if defined(__x86_64__) && defined(__GNUC__)

namespace {

// R·p + t with separate multiplies and adds in the scalar kernel's order (no FMA), so that the
// vector and scalar results agree bit for bit.
__attribute__((target("avx512f"))) inline __m512 rotateRow(const float* Rrow, float t, __m512 px,
                                                           __m512 py, __m512 pz) {
  __m512 acc = _mm512_mul_ps(_mm512_set1_ps(Rrow[0]), px);
  acc = _mm512_add_ps(acc, _mm512_mul_ps(_mm512_set1_ps(Rrow[1]), py));
  acc = _mm512_add_ps(acc, _mm512_mul_ps(_mm512_set1_ps(Rrow[2]), pz));
  return _mm512_add_ps(acc, _mm512_set1_ps(t));
}

/// Writes the first `count` lanes of (x, y, z) as `count` interleaved triples: each of the three
/// output vectors takes its lanes from x and y with one two-source permute, then the z lanes.
struct Interleaver {
  __m512i from_xy[3], from_z[3];
  __mmask16 z_lanes[3];

  __attribute__((target("avx512f"))) Interleaver() {
    alignas(64) int xy[3][16], z[3][16];
    for (int k = 0; k < 3; ++k) {
      z_lanes[k] = 0;
      for (int j = 0; j < 16; ++j) {
        const int g = 16 * k + j, point = g / 3, component = g % 3;
        xy[k][j] = point + (component == 1 ? 16 : 0);
        z[k][j] = point;
        if (component == 2) z_lanes[k] = __mmask16(z_lanes[k] | (1u << j));
      }
      from_xy[k] = _mm512_load_si512(xy[k]);
      from_z[k] = _mm512_load_si512(z[k]);
    }
  }

  __attribute__((target("avx512f"))) void store(float* dst, int count, __m512 x, __m512 y, __m512 z) const {
    for (int k = 0, left = 3 * count; k < 3 && left > 0; ++k, left -= 16) {
      const __m512 v = _mm512_mask_permutexvar_ps(_mm512_permutex2var_ps(x, from_xy[k], y), z_lanes[k], from_z[k], z);
      const __mmask16 m = left >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << left) - 1);
      _mm512_mask_storeu_ps(dst + 16 * k, m, v);
    }
  }
};

}  // namespace

__attribute__((target("avx512f,avx512bw,avx512vl"))) std::size_t projectLutAvx512(
    const LutKernelInput& in, const PointArrays& out) {
  const __m512 zero = _mm512_setzero_ps();
  const __m512 inf = _mm512_set1_ps(std::numeric_limits<float>::infinity());
  const __m512i iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const Interleaver interleave;
  std::size_t n = 0;
  for (int r = 0; r < in.height; ++r) {
    const std::size_t row_start = static_cast<std::size_t>(r) * static_cast<std::size_t>(in.width);
    const __m256i row_value = _mm256_set1_epi16(static_cast<short>(r));
    for (int c = 0; c < in.width; c += 16) {
      const int lanes_left = in.width - c;
      const __mmask16 lanes = lanes_left >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << lanes_left) - 1);
      const std::size_t i = row_start + static_cast<std::size_t>(c);
      const __m512 d = _mm512_maskz_loadu_ps(lanes, in.range + i);
      __mmask16 valid = _mm512_mask_cmp_ps_mask(lanes, d, zero, _CMP_GT_OQ);
      valid = _mm512_mask_cmp_ps_mask(valid, d, inf, _CMP_LT_OQ);
      if (valid == 0) continue;
      __m512 px = in.kx ? _mm512_mul_ps(d, _mm512_maskz_loadu_ps(lanes, in.kx + i)) : d;
      const __m512 ky = in.ky_col ? _mm512_maskz_loadu_ps(lanes, in.ky_col + c)
                                  : _mm512_maskz_loadu_ps(lanes, in.ky + i);
      const __m512 kz = in.kz_row ? _mm512_set1_ps(in.kz_row[r]) : _mm512_maskz_loadu_ps(lanes, in.kz + i);
      __m512 py = _mm512_mul_ps(d, ky);
      __m512 pz = _mm512_mul_ps(d, kz);
      if (in.R) {
        const __m512 wx = rotateRow(in.R, in.t[0], px, py, pz);
        const __m512 wy = rotateRow(in.R + 3, in.t[1], px, py, pz);
        const __m512 wz = rotateRow(in.R + 6, in.t[2], px, py, pz);
        px = wx, py = wy, pz = wz;
      }
      const int count = std::popcount(static_cast<unsigned>(valid));
      const __mmask16 head = count == 16 ? __mmask16(0xFFFF) : __mmask16((1u << count) - 1);
      // Compress in registers, then a masked store of the first `count` lanes: cheaper than a
      // compress-store to memory on current Intel cores.
      const __m512 cx = _mm512_maskz_compress_ps(valid, px), cy = _mm512_maskz_compress_ps(valid, py),
                   cz = _mm512_maskz_compress_ps(valid, pz);
      if (out.xyz) {
        interleave.store(out.xyz + 3 * n, count, cx, cy, cz);
      } else {
        _mm512_mask_storeu_ps(out.x + n, head, cx);
        _mm512_mask_storeu_ps(out.y + n, head, cy);
        _mm512_mask_storeu_ps(out.z + n, head, cz);
      }
      if (out.col) {
        const __m512i cols = _mm512_add_epi32(_mm512_set1_epi32(c), iota);
        const __m256i packed = _mm512_maskz_cvtepi32_epi16(head, _mm512_maskz_compress_epi32(valid, cols));
        _mm256_mask_storeu_epi16(out.col + n, head, packed);
        _mm256_mask_storeu_epi16(out.row + n, head, row_value);
      }
      n += static_cast<std::size_t>(count);
    }
  }
  return n;
}

#else

std::size_t projectLutAvx512(const LutKernelInput& in, const PointArrays& out) {
  return projectLutScalar(in, out);
}

#endif

}  // namespace rangemap::detail
