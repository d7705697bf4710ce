#include "PngFastPath.h"

#include <rangemap/core/KernelLevel.h>
#include <rangemap/files/ImageFiles.h>

#include <libdeflate.h>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define RANGEMAP_HAVE_AVX512_UNFILTER 1
#endif

#include <bit>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace rangemap::detail {
namespace {

std::uint32_t bigEndian32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | std::uint32_t(p[3]);
}

bool isType(const std::uint8_t* type, const char* name) { return std::memcmp(type, name, 4) == 0; }

struct Header {
  std::uint32_t width = 0, height = 0;
  int depth = 0, channels = 0;
};

/// IHDR of the layouts this path decodes.
bool parseHeader(const std::uint8_t* d, std::uint32_t length, Header& h) {
  if (length != 13) return false;
  h.width = bigEndian32(d);
  h.height = bigEndian32(d + 4);
  h.depth = d[8];
  const int colour = d[9];
  if (d[10] != 0 || d[11] != 0 || d[12] != 0) return false;  // deflate, adaptive filters, not interlaced
  if (h.depth != 8 && h.depth != 16) return false;
  h.channels = colour == 0 ? 1 : colour == 2 ? 3 : colour == 6 ? 4 : 0;
  if (h.channels == 0) return false;  // palette and grey+alpha go to libpng
  // Sizes libpng refuses go to it, for its message.
  return h.width > 0 && h.height > 0 && h.width <= std::uint32_t(kMaxImageSide) && h.height <= std::uint32_t(kMaxImageSide) &&
         std::uint64_t(h.width) * h.height <= kMaxImagePixels;
}

/// The concatenated IDAT data and the header, if the chunks are those of an image this path
/// decodes: IHDR first, IDATs in one run, IEND; critical chunks' CRCs right; no other critical
/// chunk and no tRNS (ancillary chunks change no pixel libpng gives here, so they are skipped).
bool readChunks(std::span<const std::uint8_t> b, Header& h, std::vector<std::uint8_t>& idat) {
  static constexpr std::uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  if (b.size() < 8 || std::memcmp(b.data(), kSignature, 8) != 0) return false;
  std::size_t at = 8;
  bool header = false, in_idat = false, idat_done = false;
  idat.clear();
  while (true) {
    if (b.size() - at < 12) return false;  // truncated before IEND
    const std::uint32_t length = bigEndian32(b.data() + at);
    if (length > 0x7FFFFFFFu || b.size() - at - 12 < length) return false;
    const std::uint8_t* type = b.data() + at + 4;
    const std::uint8_t* data = type + 4;
    for (int i = 0; i < 4; ++i) {
      const std::uint8_t c = type[i] & 0xDF;  // upper case
      if (c < 'A' || c > 'Z') return false;   // not a chunk name: libpng rejects it
    }
    const bool critical = (type[0] & 0x20) == 0;
    if (critical && libdeflate_crc32(0, type, std::size_t(length) + 4) != bigEndian32(data + length)) return false;
    if (!header) {
      if (!isType(type, "IHDR") || !parseHeader(data, length, h)) return false;
      header = true;
    } else if (isType(type, "IDAT")) {
      if (idat_done) return false;
      in_idat = true;
      idat.insert(idat.end(), data, data + length);
    } else if (isType(type, "IEND")) {
      return in_idat;
    } else if (critical || isType(type, "tRNS")) {
      return false;
    } else if (in_idat) {
      idat_done = true;
    }
    at += std::size_t(length) + 12;
  }
}

int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/// Undoes one row's filter in place (`prior`: the row above, unfiltered; zeros for the first).
/// Bpp is a template argument so that the left neighbours stay in registers.
template <int Bpp>
bool unfilterRow(int filter, std::uint8_t* row, const std::uint8_t* prior, std::size_t n) {
  switch (filter) {
  case 0:
    return true;
  case 1:
    for (std::size_t i = Bpp; i < n; ++i) row[i] = std::uint8_t(row[i] + row[i - Bpp]);
    return true;
  case 2:
    for (std::size_t i = 0; i < n; ++i) row[i] = std::uint8_t(row[i] + prior[i]);
    return true;
  case 3:
    for (std::size_t i = 0; i < Bpp; ++i) row[i] = std::uint8_t(row[i] + (prior[i] >> 1));
    for (std::size_t i = Bpp; i < n; ++i) row[i] = std::uint8_t(row[i] + ((row[i - Bpp] + prior[i]) >> 1));
    return true;
  case 4:
    for (std::size_t i = 0; i < Bpp; ++i) row[i] = std::uint8_t(row[i] + prior[i]);
    for (std::size_t i = Bpp; i < n; ++i) row[i] = std::uint8_t(row[i] + paeth(row[i - Bpp], prior[i], prior[i - Bpp]));
    return true;
  default:
    return false;  // libpng: "bad adaptive filter value"
  }
}

#ifdef RANGEMAP_HAVE_AVX512_UNFILTER
/// The Sub filter undone 64 bytes a step, for pixels of an even number of bytes (16-bit samples,
/// or 8-bit grey-alpha and RGBA): each byte becomes the sum (mod 256) of itself and every byte a
/// whole number of pixels before it in the row, a prefix sum with a stride of one pixel found
/// in log steps inside the vector (16-bit lanes moved by 1, 2, 4... pixels), plus the sums of the
/// previous vector's last pixel. The scalar loop is one serial chain of byte adds.
[[gnu::target("avx512f,avx512bw")]] void unfilterSubAvx512(std::uint8_t* row, std::size_t n, int bpp) {
  const int pixel = bpp / 2;  // in 16-bit lanes
  __m512i moves[5];
  __mmask32 kept[5];
  int steps = 0;
  alignas(64) std::uint16_t lanes[32];
  for (int k = pixel; k < 32; k *= 2, ++steps) {
    for (int i = 0; i < 32; ++i) lanes[i] = std::uint16_t(i >= k ? i - k : 0);
    moves[steps] = _mm512_load_si512(lanes);
    kept[steps] = __mmask32(~((std::uint64_t{1} << k) - 1));
  }
  for (int i = 0; i < 32; ++i) lanes[i] = std::uint16_t(32 - pixel + i % pixel);
  const __m512i last_pixel = _mm512_load_si512(lanes);
  __m512i carry = _mm512_setzero_si512();
  for (std::size_t i = 0; i < n; i += 64) {
    const __mmask64 bytes = n - i >= 64 ? ~__mmask64{0} : (__mmask64{1} << (n - i)) - 1;
    __m512i x = _mm512_maskz_loadu_epi8(bytes, row + i);
    for (int s = 0; s < steps; ++s) x = _mm512_add_epi8(x, _mm512_maskz_permutexvar_epi16(kept[s], moves[s], x));
    x = _mm512_add_epi8(x, carry);
    _mm512_mask_storeu_epi8(row + i, bytes, x);
    carry = _mm512_permutexvar_epi16(last_pixel, x);
  }
}
#endif

bool unfilterRow(int bpp, int filter, std::uint8_t* row, const std::uint8_t* prior, std::size_t n) {
#ifdef RANGEMAP_HAVE_AVX512_UNFILTER
  if (filter == 1 && bpp % 2 == 0 && kernelsMayUse(KernelLevel::avx512)) {
    unfilterSubAvx512(row, n, bpp);
    return true;
  }
#endif
  switch (bpp) {
  case 1: return unfilterRow<1>(filter, row, prior, n);
  case 2: return unfilterRow<2>(filter, row, prior, n);
  case 3: return unfilterRow<3>(filter, row, prior, n);
  case 4: return unfilterRow<4>(filter, row, prior, n);
  case 6: return unfilterRow<6>(filter, row, prior, n);
  default: return unfilterRow<8>(filter, row, prior, n);
  }
}

/// One unfiltered PNG row (RGB(A), big-endian samples) as a row of the output (BGR(A), host order).
void convertRow(const std::uint8_t* src, std::uint8_t* dst, const Header& h) {
  const std::size_t samples = std::size_t(h.width) * std::size_t(h.channels);
  if (h.depth == 8) {
    if (h.channels == 1) {
      std::memcpy(dst, src, samples);
      return;
    }
    for (std::size_t i = 0; i < samples; i += std::size_t(h.channels)) {
      dst[i] = src[i + 2], dst[i + 1] = src[i + 1], dst[i + 2] = src[i];
      if (h.channels == 4) dst[i + 3] = src[i + 3];
    }
    return;
  }
  auto* out = reinterpret_cast<std::uint16_t*>(dst);
  auto sample = [&](std::size_t i) { return std::uint16_t(src[2 * i] << 8 | src[2 * i + 1]); };
  if (h.channels == 1) {
    for (std::size_t i = 0; i < samples; ++i) out[i] = sample(i);
    return;
  }
  for (std::size_t i = 0; i < samples; i += std::size_t(h.channels)) {
    out[i] = sample(i + 2), out[i + 1] = sample(i + 1), out[i + 2] = sample(i);
    if (h.channels == 4) out[i + 3] = sample(i + 3);
  }
}

struct Decompressor {
  std::unique_ptr<libdeflate_decompressor, void (*)(libdeflate_decompressor*)> d{libdeflate_alloc_decompressor(),
                                                                                  libdeflate_free_decompressor};
};

}  // namespace

bool decodePngFast(std::span<const std::uint8_t> bytes, cv::Mat& out) {
  static_assert(std::endian::native == std::endian::little, "16-bit samples are swapped to little-endian");
  // Kept per thread: a frame's buffers are reused by the next frame instead of being faulted in.
  thread_local std::vector<std::uint8_t> idat, raw;
  thread_local Decompressor inflater;
  Header h;
  if (!inflater.d || !readChunks(bytes, h, idat)) return false;
  const std::size_t bpp = std::size_t(h.channels) * std::size_t(h.depth / 8);
  const std::size_t row_bytes = std::size_t(h.width) * bpp;
  raw.resize(std::size_t(h.height) * (row_bytes + 1));
  // With no place for the output size, libdeflate succeeds only when the data fills the buffer
  // exactly: short or excess image data falls back to libpng.
  if (libdeflate_zlib_decompress(inflater.d.get(), idat.data(), idat.size(), raw.data(), raw.size(), nullptr) !=
      LIBDEFLATE_SUCCESS) {
    return false;
  }
  const std::vector<std::uint8_t> zeros(row_bytes, 0);
  const std::uint8_t* prior = zeros.data();
  for (std::size_t r = 0; r < h.height; ++r) {
    std::uint8_t* line = raw.data() + r * (row_bytes + 1);
    if (!unfilterRow(int(bpp), line[0], line + 1, prior, row_bytes)) return false;
    prior = line + 1;
  }
  out.create(int(h.height), int(h.width), CV_MAKETYPE(h.depth == 16 ? CV_16U : CV_8U, h.channels));
  for (std::size_t r = 0; r < h.height; ++r) convertRow(raw.data() + r * (row_bytes + 1) + 1, out.ptr(int(r)), h);
  return true;
}

}  // namespace rangemap::detail
