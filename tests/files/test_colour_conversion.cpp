// rangemap's colour conversions against OpenCV imgproc's cv::cvtColor, the reference they
// replace in the readers and writers: the same pixels, for every BGR colour there is.
#include <ImageAsserts.h>
#include <rangemap/files/ColourConversion.h>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

using namespace rangemap;
using test::expectSamePixels;

namespace {

/// Every 24-bit colour once: pixel (r, c) of the 4096 × 4096 image is colour r · 4096 + c.
cv::Mat everyColour(int channels) {
  cv::Mat img(4096, 4096, CV_8UC(channels));
  for (int r = 0; r < img.rows; ++r) {
    auto* p = img.ptr<std::uint8_t>(r);
    for (int c = 0; c < img.cols; ++c, p += channels) {
      const std::uint32_t colour = std::uint32_t(r) * 4096 + std::uint32_t(c);
      p[0] = std::uint8_t(colour), p[1] = std::uint8_t(colour >> 8), p[2] = std::uint8_t(colour >> 16);
      if (channels == 4) p[3] = std::uint8_t(colour * 7);
    }
  }
  return img;
}

cv::Mat converted(const cv::Mat& img, int code) {
  cv::Mat out;
  cv::cvtColor(img, out, code);
  return out;
}

}  // namespace

TEST(ColourConversion, GreyIsOpenCvsForEveryColour) {
  const cv::Mat bgr = everyColour(3), bgra = everyColour(4);
  expectSamePixels(greyOf(bgr), converted(bgr, cv::COLOR_BGR2GRAY));
  expectSamePixels(greyOf(bgra), converted(bgra, cv::COLOR_BGRA2GRAY));
}

TEST(ColourConversion, ChannelOrdersAreOpenCvs) {
  const cv::Mat bgr = everyColour(3), bgra = everyColour(4);
  expectSamePixels(swapRedAndBlue(bgr), converted(bgr, cv::COLOR_RGB2BGR));
  expectSamePixels(bgrOf(bgra), converted(bgra, cv::COLOR_BGRA2BGR));
  cv::Mat grey(5, 7, CV_8UC1);
  cv::randu(grey, 0, 256);
  expectSamePixels(bgrOf(grey), converted(grey, cv::COLOR_GRAY2BGR));
}

TEST(ColourConversion, AViewIntoALargerImageIsReadRowByRow) {
  const cv::Mat bgr = everyColour(3);
  const cv::Mat view = bgr(cv::Rect(3, 5, 101, 17));
  ASSERT_FALSE(view.isContinuous());
  expectSamePixels(greyOf(view), converted(view, cv::COLOR_BGR2GRAY));
  expectSamePixels(swapRedAndBlue(view), converted(view, cv::COLOR_RGB2BGR));
}

TEST(ColourConversion, OtherTypesAreRefused) {
  EXPECT_THROW(greyOf(cv::Mat(2, 2, CV_16UC3)), std::invalid_argument);
  EXPECT_THROW(greyOf(cv::Mat(2, 2, CV_8UC1)), std::invalid_argument);
  EXPECT_THROW(swapRedAndBlue(cv::Mat(2, 2, CV_8UC4)), std::invalid_argument);
  EXPECT_THROW(bgrOf(cv::Mat(2, 2, CV_8UC3)), std::invalid_argument);
}
