// rangemap's PNG/JPEG decoding (libpng, libjpeg-turbo) against OpenCV's imgcodecs, the reference
// it replaces: same pixels for the same bytes, in every mode.
#include <ImageAsserts.h>
#include <TestData.h>
#include <rangemap/files/FileError.h>
#include <rangemap/files/ImageFiles.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <png.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

using namespace rangemap;

namespace {

std::vector<std::uint8_t> fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::vector<std::uint8_t> encoded(const std::string& ext, const cv::Mat& img, const std::vector<int>& params = {}) {
  std::vector<std::uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(ext, img, bytes, params));
  return bytes;
}

using test::expectSamePixels;

/// Every mode against the matching cv::imdecode flag.
void expectAsOpenCvDecodes(const std::vector<std::uint8_t>& bytes) {
  expectSamePixels(decodeImage(bytes, ImageMode::unchanged), cv::imdecode(bytes, cv::IMREAD_UNCHANGED));
  expectSamePixels(decodeImage(bytes, ImageMode::colour), cv::imdecode(bytes, cv::IMREAD_COLOR));
  expectSamePixels(decodeImage(bytes, ImageMode::grey), cv::imdecode(bytes, cv::IMREAD_GRAYSCALE));
}

cv::Mat gradient(int type) {
  cv::Mat img(37, 53, type);
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols * img.channels(); ++c) {
      const int v = (r * 131 + c * 71) % 256;
      if (img.depth() == CV_16U) {
        img.ptr<std::uint16_t>(r)[c] = static_cast<std::uint16_t>(v * 257 + r);
      } else {
        img.ptr<std::uint8_t>(r)[c] = static_cast<std::uint8_t>(v);
      }
    }
  }
  return img;
}

/// A PNG written with libpng's own options that OpenCV's writer never uses: Adam7 interlacing,
/// a palette, a transparent colour. `rows` are the PNG's own samples (RGB order).
struct PngSpec {
  int width = 0, height = 0, bit_depth = 8, colour_type = PNG_COLOR_TYPE_RGB;
  bool interlaced = false;
  std::vector<png_color> palette;
  std::vector<png_byte> palette_alpha;  // tRNS of a palette image
  bool grey_transparent = false;        // tRNS of a grey or RGB image: 0 (black) is transparent
  std::vector<std::vector<png_byte>> rows;
};

std::vector<std::uint8_t> writeWithLibpng(const PngSpec& spec) {
  std::vector<std::uint8_t> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    ADD_FAILURE() << "libpng could not write the test image";
    return {};
  }
  png_set_write_fn(
      png, &out,
      [](png_structp p, png_bytep data, png_size_t n) {
        auto* o = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(p));
        o->insert(o->end(), data, data + n);
      },
      nullptr);
  png_set_IHDR(png, info, png_uint_32(spec.width), png_uint_32(spec.height), spec.bit_depth, spec.colour_type,
               spec.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (!spec.palette.empty()) png_set_PLTE(png, info, spec.palette.data(), int(spec.palette.size()));
  if (!spec.palette_alpha.empty()) png_set_tRNS(png, info, spec.palette_alpha.data(), int(spec.palette_alpha.size()), nullptr);
  png_color_16 transparent{};  // black (or grey 0) is transparent
  if (spec.grey_transparent) png_set_tRNS(png, info, nullptr, 0, &transparent);
  png_write_info(png, info);
  if (spec.bit_depth == 16) png_set_swap(png);
  std::vector<png_bytep> rows;
  for (const auto& r : spec.rows) rows.push_back(const_cast<png_bytep>(r.data()));
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

/// Rows of `bytes_per_pixel`-byte pixels with varied values (16-bit samples little-endian).
std::vector<std::vector<png_byte>> patternRows(int w, int h, int bytes_per_pixel, int modulo = 256) {
  std::vector<std::vector<png_byte>> rows(std::size_t(h), std::vector<png_byte>(std::size_t(w * bytes_per_pixel)));
  for (int r = 0; r < h; ++r) {
    for (int i = 0; i < w * bytes_per_pixel; ++i) rows[std::size_t(r)][std::size_t(i)] = png_byte((r * 37 + i * 11 + r * i) % modulo);
  }
  return rows;
}

}  // namespace

TEST(ImageFiles, InterlacedPaletteAndTransparentPngsDecodeAsOpenCvDecodesThem) {
  PngSpec rgb;
  rgb.width = 29, rgb.height = 23, rgb.interlaced = true, rgb.rows = patternRows(29, 23, 3);
  expectAsOpenCvDecodes(writeWithLibpng(rgb));

  PngSpec deep = rgb;
  deep.bit_depth = 16, deep.colour_type = PNG_COLOR_TYPE_GRAY, deep.rows = patternRows(29, 23, 2);
  expectAsOpenCvDecodes(writeWithLibpng(deep));

  PngSpec palette;
  palette.width = 31, palette.height = 17, palette.colour_type = PNG_COLOR_TYPE_PALETTE;
  for (int i = 0; i < 16; ++i) palette.palette.push_back(png_color{png_byte(i * 16), png_byte(255 - i * 9), png_byte(i * 5)});
  palette.rows = patternRows(31, 17, 1, 16);
  expectAsOpenCvDecodes(writeWithLibpng(palette));
  palette.palette_alpha = {0, 128, 255, 7};
  const auto with_alpha = writeWithLibpng(palette);
  expectAsOpenCvDecodes(with_alpha);
  EXPECT_EQ(decodeImage(with_alpha, ImageMode::unchanged).type(), CV_8UC4);

  PngSpec grey;
  grey.width = 19, grey.height = 11, grey.colour_type = PNG_COLOR_TYPE_GRAY, grey.bit_depth = 4, grey.interlaced = true;
  grey.rows = patternRows(10, 11, 1);  // 4-bit samples: two per byte
  expectAsOpenCvDecodes(writeWithLibpng(grey));

  PngSpec grey_alpha;  // grey + alpha: BGRA
  grey_alpha.width = 21, grey_alpha.height = 8, grey_alpha.colour_type = PNG_COLOR_TYPE_GRAY_ALPHA;
  grey_alpha.rows = patternRows(21, 8, 2);
  expectAsOpenCvDecodes(writeWithLibpng(grey_alpha));

  PngSpec rgb_keyed = rgb;  // RGB with a transparent colour: BGRA
  rgb_keyed.interlaced = false, rgb_keyed.grey_transparent = true;
  expectAsOpenCvDecodes(writeWithLibpng(rgb_keyed));

  PngSpec keyed;  // 8-bit grey whose value 0 is transparent: stays grey
  keyed.width = 13, keyed.height = 9, keyed.colour_type = PNG_COLOR_TYPE_GRAY, keyed.grey_transparent = true;
  keyed.rows = patternRows(13, 9, 1, 5);
  expectAsOpenCvDecodes(writeWithLibpng(keyed));
}

TEST(ImageFiles, RealTumFramesDecodeAsOpenCvDecodesThem) {
  const std::string depth = test::projectData("tum_rgbd_fr1_rpy_10/depth/1305031229.528784.png").string();
  const cv::Mat ours = readImageFile(depth, ImageMode::unchanged);
  EXPECT_EQ(ours.type(), CV_16UC1);
  expectSamePixels(ours, cv::imread(depth, cv::IMREAD_UNCHANGED));
  const std::string rgb = test::projectData("tum_rgbd_fr1_rpy_10/rgb/1305031229.528748.png").string();
  expectAsOpenCvDecodes(fileBytes(rgb));
}

TEST(ImageFiles, PngLayoutsDecodeAsOpenCvDecodesThem) {
  for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3}) {
    SCOPED_TRACE(type);
    expectAsOpenCvDecodes(encoded(".png", gradient(type)));
  }
  // One bit per pixel (OpenCV's bilevel writer): expanded to 0/255.
  cv::Mat bilevel = gradient(CV_8UC1) > 128;
  expectAsOpenCvDecodes(encoded(".png", bilevel, {cv::IMWRITE_PNG_BILEVEL, 1}));
}

TEST(ImageFiles, JpegDecodesAsOpenCvDecodesIt) {
  expectAsOpenCvDecodes(encoded(".jpg", gradient(CV_8UC3)));
  const auto grey = encoded(".jpg", gradient(CV_8UC1));
  expectAsOpenCvDecodes(grey);
  EXPECT_EQ(decodeImage(grey, ImageMode::unchanged).type(), CV_8UC1);
}

TEST(ImageFiles, EncodedPngRoundTrips) {
  for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1}) {
    SCOPED_TRACE(type);
    const cv::Mat img = gradient(type);
    const auto png = encodePng(img);
    expectSamePixels(cv::imdecode(png, cv::IMREAD_UNCHANGED), img);
    expectSamePixels(decodeImage(png, ImageMode::unchanged), img);
  }
  EXPECT_THROW(encodePng(cv::Mat(4, 4, CV_32FC1)), std::invalid_argument);
}

TEST(ImageFiles, BadBytesAreClearErrors) {
  auto png = encoded(".png", gradient(CV_16UC1));
  const std::vector<std::uint8_t> truncated(png.begin(), png.begin() + std::ptrdiff_t(png.size() / 2));
  EXPECT_THROW(decodeImage(truncated, ImageMode::unchanged), std::runtime_error);
  const std::vector<std::uint8_t> text = {'h', 'e', 'l', 'l', 'o', ' ', 'p', 'n', 'g'};
  try {
    decodeImage(text, ImageMode::unchanged);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a PNG or JPEG"), std::string::npos);
  }
  // A header claiming 200000 x 200000 pixels is refused before anything is allocated.
  auto huge = png;
  for (int i = 0; i < 2; ++i) {
    const std::uint32_t side = 200000;
    for (int b = 0; b < 4; ++b) huge[16 + 4 * i + b] = static_cast<std::uint8_t>(side >> (24 - 8 * b));
  }
  EXPECT_THROW(decodeImage(huge, ImageMode::unchanged), std::runtime_error);
  const auto jpeg = encoded(".jpg", gradient(CV_8UC3));
  const std::vector<std::uint8_t> cut(jpeg.begin(), jpeg.begin() + 40);
  EXPECT_THROW(decodeImage(cut, ImageMode::colour), std::runtime_error);
}

TEST(ImageFiles, FileErrorsNameThePath) {
  test::TempDir dir;
  try {
    readImageFile(dir.str("nowhere.png"), ImageMode::unchanged);
    FAIL();
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), dir.str("nowhere.png"));
  }
  const std::string bad = dir.str("bad.png");
  std::ofstream(bad) << "not an image";
  try {
    readImageFile(bad, ImageMode::colour);
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not a PNG or JPEG"), std::string::npos);
  }
}

// A reader decoding frame after frame into one image reuses its pixels when the size and type
// match, and the pixels are those of each file in turn; any other file gets an image of its own.
TEST(ImageFiles, DecodingIntoAnImageReusesItsPixels) {
  test::TempDir dir;
  const std::string depth_dir = test::projectData("tum_rgbd_fr1_rpy_10/depth").string();
  std::vector<std::string> frames;
  for (const auto& entry : std::filesystem::directory_iterator(depth_dir)) frames.push_back(entry.path().string());
  std::sort(frames.begin(), frames.end());
  ASSERT_GE(frames.size(), 3u);
  cv::Mat scratch;
  readImageFile(frames[0], ImageMode::unchanged, scratch);
  const std::uint8_t* pixels = scratch.data;
  for (std::size_t i = 1; i < 3; ++i) {
    readImageFile(frames[i], ImageMode::unchanged, scratch);
    EXPECT_EQ(scratch.data, pixels) << frames[i];
    expectSamePixels(scratch, cv::imread(frames[i], cv::IMREAD_UNCHANGED));
  }
  // Another size and type (a colour image), then a file that is no image: an error naming it.
  const std::string small = dir.str("small.png");
  ASSERT_TRUE(cv::imwrite(small, gradient(CV_8UC3)));
  readImageFile(small, ImageMode::unchanged, scratch);
  expectSamePixels(scratch, cv::imread(small, cv::IMREAD_UNCHANGED));
  const std::string bad = dir.str("bad.png");
  std::ofstream(bad) << "not an image";
  EXPECT_THROW(readImageFile(bad, ImageMode::unchanged, scratch), FileError);
}
