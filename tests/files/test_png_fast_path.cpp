// The libdeflate PNG path against two references: OpenCV's imdecode and rangemap's own libpng
// path, on PNGs written here by hand (so every filter type appears in every layout, which
// libpng's and OpenCV's writers never guarantee) and on damaged ones, which must go to libpng.
#include "PngFastPath.h"

#include <ImageAsserts.h>
#include <KernelLevelGuard.h>

#include <rangemap/files/ImageFiles.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <zlib.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace rangemap;

namespace {

void putBigEndian32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(std::uint8_t(v >> s));
}

void putChunk(std::vector<std::uint8_t>& out, const char* type, const std::vector<std::uint8_t>& data) {
  putBigEndian32(out, std::uint32_t(data.size()));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  putBigEndian32(out, std::uint32_t(crc32(0, out.data() + start, uInt(out.size() - start))));
}

int paethPredictor(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/// A PNG of `rows` (the PNG's own bytes: RGB order, big-endian samples), row r filtered with
/// filter_of(r), its data split into IDATs of `idat_size` bytes.
struct HandPng {
  int width = 0, height = 0, depth = 8, colour = 0;  // colour: 0 grey, 2 RGB, 6 RGBA
  std::vector<std::vector<std::uint8_t>> rows;
  int (*filter_of)(int) = [](int r) { return r % 5; };
  std::size_t idat_size = 97;

  int bpp() const { return (colour == 0 ? 1 : colour == 2 ? 3 : 4) * depth / 8; }

  std::vector<std::uint8_t> scanlines() const {
    std::vector<std::uint8_t> raw;
    const std::vector<std::uint8_t> zeros(rows[0].size(), 0);
    for (int r = 0; r < height; ++r) {
      const auto& x = rows[std::size_t(r)];
      const auto& up = r == 0 ? zeros : rows[std::size_t(r - 1)];
      const int f = filter_of(r), b = bpp();
      raw.push_back(std::uint8_t(f));
      for (std::size_t i = 0; i < x.size(); ++i) {
        const int a = i >= std::size_t(b) ? x[i - std::size_t(b)] : 0, u = up[i];
        const int c = i >= std::size_t(b) ? up[i - std::size_t(b)] : 0;
        const int predicted = f == 0 ? 0 : f == 1 ? a : f == 2 ? u : f == 3 ? (a + u) / 2 : paethPredictor(a, u, c);
        raw.push_back(std::uint8_t(x[i] - predicted));
      }
    }
    return raw;
  }

  std::vector<std::uint8_t> bytes(const std::vector<std::uint8_t>& raw) const {
    std::vector<std::uint8_t> out = {137, 80, 78, 71, 13, 10, 26, 10};
    std::vector<std::uint8_t> ihdr;
    putBigEndian32(ihdr, std::uint32_t(width));
    putBigEndian32(ihdr, std::uint32_t(height));
    ihdr.insert(ihdr.end(), {std::uint8_t(depth), std::uint8_t(colour), 0, 0, 0});
    putChunk(out, "IHDR", ihdr);
    putChunk(out, "tEXt", {'C', 'o', 'm', 'm', 'e', 'n', 't', 0, 'h', 'i'});  // ancillary: skipped
    uLongf size = compressBound(uLong(raw.size()));
    std::vector<std::uint8_t> z(size);
    EXPECT_EQ(compress2(z.data(), &size, raw.data(), uLong(raw.size()), 6), Z_OK);
    z.resize(size);
    for (std::size_t at = 0; at < z.size(); at += idat_size) {
      putChunk(out, "IDAT", std::vector<std::uint8_t>(z.begin() + std::ptrdiff_t(at),
                                                      z.begin() + std::ptrdiff_t(std::min(z.size(), at + idat_size))));
    }
    putChunk(out, "IEND", {});
    return out;
  }
  std::vector<std::uint8_t> bytes() const { return bytes(scanlines()); }
};

HandPng pattern(int depth, int colour, int width = 37, int height = 23) {
  HandPng p;
  p.width = width, p.height = height, p.depth = depth, p.colour = colour;
  const std::size_t row_bytes = std::size_t(width * p.bpp());
  std::uint32_t state = 12345u + std::uint32_t(depth * 7 + colour);
  for (int r = 0; r < height; ++r) {
    std::vector<std::uint8_t> row(row_bytes);
    for (std::size_t i = 0; i < row_bytes; ++i) {
      state = state * 1664525u + 1013904223u;
      // Smooth runs with noise: small and large filter residues, wrap-around in every filter.
      row[i] = std::uint8_t((r * 5 + int(i) * 3) % 256 + int(state >> 29));
    }
    p.rows.push_back(row);
  }
  return p;
}

/// decodeImage and libpng agree, in every mode, whether the fast path took the image or not.
void expectAsLibpngAndOpenCv(const std::vector<std::uint8_t>& png) {
  test::expectSamePixels(decodeImage(png, ImageMode::unchanged), cv::imdecode(png, cv::IMREAD_UNCHANGED));
  test::expectSamePixels(decodeImage(png, ImageMode::unchanged), detail::decodePngWithLibpng(png));
  test::expectSamePixels(decodeImage(png, ImageMode::colour), cv::imdecode(png, cv::IMREAD_COLOR));
  test::expectSamePixels(decodeImage(png, ImageMode::grey), cv::imdecode(png, cv::IMREAD_GRAYSCALE));
}

}  // namespace

TEST(PngFastPath, EveryFilterInEveryLayoutDecodesAsLibpngDoes) {
  for (int depth : {8, 16}) {
    for (int colour : {0, 2, 6}) {
      SCOPED_TRACE("depth " + std::to_string(depth) + ", colour type " + std::to_string(colour));
      const HandPng spec = pattern(depth, colour);
      const auto png = spec.bytes();
      cv::Mat fast;
      ASSERT_TRUE(detail::decodePngFast(png, fast)) << "the fast path must take this layout";
      test::expectSamePixels(fast, detail::decodePngWithLibpng(png));
      expectAsLibpngAndOpenCv(png);
    }
  }
}

// The Sub filter on every row, for the vector kernel (pixels of 2, 4, 6 and 8 bytes) and the
// scalar loop alike: rows of several vectors and a partial one, and rows shorter than a vector.
TEST(PngFastPath, SubFilteredRowsDecodeAsLibpngDoesWithEitherKernel) {
  for (const KernelLevel level : test::levelsThisCpuRuns({KernelLevel::scalar, KernelLevel::avx512})) {
    const test::ScopedKernelLevel forced(level);
    for (int depth : {8, 16}) {
      for (int colour : {0, 2, 6}) {
        for (int width : {5, 203}) {
          SCOPED_TRACE(std::string(kernelLevelName(level)) + ", depth " + std::to_string(depth) + ", colour type " +
                       std::to_string(colour) + ", width " + std::to_string(width));
          HandPng spec = pattern(depth, colour, width, 7);
          spec.filter_of = [](int) { return 1; };
          const auto png = spec.bytes();
          cv::Mat fast;
          ASSERT_TRUE(detail::decodePngFast(png, fast));
          test::expectSamePixels(fast, detail::decodePngWithLibpng(png));
        }
      }
    }
  }
  RANGEMAP_SKIP_UNLESS_CPU_RUNS(KernelLevel::avx512);
}

TEST(PngFastPath, OnePixelWideAndOneRowImages) {
  for (auto [w, h] : {std::pair{1, 9}, std::pair{11, 1}}) {
    const auto png = pattern(16, 2, w, h).bytes();
    cv::Mat fast;
    ASSERT_TRUE(detail::decodePngFast(png, fast));
    test::expectSamePixels(fast, detail::decodePngWithLibpng(png));
  }
}

TEST(PngFastPath, DamagedOrUnusualPngsGoToLibpng) {
  const HandPng spec = pattern(16, 0);
  const auto good = spec.bytes();
  cv::Mat out;
  auto declined = [&](const std::vector<std::uint8_t>& png) { return !detail::decodePngFast(png, out); };

  // A flipped bit in image data: the IDAT CRC no longer matches, and libpng reports it.
  auto bad_crc = good;
  bad_crc[good.size() - 40] ^= 0x10;
  EXPECT_TRUE(declined(bad_crc));
  EXPECT_THROW(decodeImage(bad_crc, ImageMode::unchanged), std::runtime_error);

  // Truncated inside the image data, and cut before IEND.
  EXPECT_TRUE(declined(std::vector<std::uint8_t>(good.begin(), good.begin() + std::ptrdiff_t(good.size() / 2))));
  EXPECT_THROW(decodeImage(std::vector<std::uint8_t>(good.begin(), good.begin() + std::ptrdiff_t(good.size() / 2)),
                           ImageMode::unchanged),
               std::runtime_error);
  EXPECT_TRUE(declined(std::vector<std::uint8_t>(good.begin(), good.end() - 12)));

  // A filter byte that is no filter: libpng rejects the image.
  auto raw = spec.scanlines();
  raw[0] = 7;
  const auto bad_filter = spec.bytes(raw);
  EXPECT_TRUE(declined(bad_filter));
  EXPECT_THROW(decodeImage(bad_filter, ImageMode::unchanged), std::runtime_error);

  // Image data one row short, and one row too long: whatever libpng makes of them, decodeImage
  // gives the same.
  auto short_raw = spec.scanlines();
  short_raw.resize(short_raw.size() - spec.rows[0].size() - 1);
  auto long_raw = spec.scanlines();
  long_raw.insert(long_raw.end(), long_raw.begin(), long_raw.begin() + std::ptrdiff_t(spec.rows[0].size() + 1));
  for (const auto& png : {spec.bytes(short_raw), spec.bytes(long_raw)}) {
    EXPECT_TRUE(declined(png));
    try {
      const cv::Mat libpng = detail::decodePngWithLibpng(png);
      test::expectSamePixels(decodeImage(png, ImageMode::unchanged), libpng);
    } catch (const std::runtime_error&) {
      EXPECT_THROW(decodeImage(png, ImageMode::unchanged), std::runtime_error);
    }
  }

  // Interlaced, palette and grey+alpha layouts are libpng's (they decode as OpenCV decodes them:
  // test_image_files), as are images with a transparent colour.
  for (int type : {3, 4}) {
    auto other = good;
    other[8 + 8 + 9] = std::uint8_t(type);  // IHDR colour type; the CRC is then wrong too
    EXPECT_TRUE(declined(other));
  }
}
