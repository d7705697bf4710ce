// rangemap's PNG/JPEG decoding (libpng, libjpeg-turbo) against OpenCV's imgcodecs, the reference
// it replaces: same pixels for the same bytes, in every mode.
#include <TestData.h>
#include <rangemap/observation/FileError.h>
#include <rangemap/observation/ImageFiles.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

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

void expectSamePixels(const cv::Mat& ours, const cv::Mat& opencv) {
  ASSERT_EQ(ours.type(), opencv.type());
  ASSERT_EQ(ours.size(), opencv.size());
  EXPECT_EQ(cv::norm(ours, opencv, cv::NORM_INF), 0.0);
}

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

}  // namespace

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
