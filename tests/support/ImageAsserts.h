#pragma once
// Pixel-for-pixel comparison of decoded images, for the decoder tests.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace rangemap::test {

inline void expectSamePixels(const cv::Mat& ours, const cv::Mat& reference) {
  ASSERT_EQ(ours.type(), reference.type());
  ASSERT_EQ(ours.size(), reference.size());
  EXPECT_EQ(cv::norm(ours, reference, cv::NORM_INF), 0.0);
}

}  // namespace rangemap::test
