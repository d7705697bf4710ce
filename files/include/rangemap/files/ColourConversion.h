#pragma once

#include <opencv2/core.hpp>

// The colour conversions rangemap's image readers and writers make, pixel for pixel as OpenCV's
// cv::cvtColor makes them (tested against it), without OpenCV imgproc: linked, imgproc is paid
// for at every process's start-up (maps/io/src/PreviewModule.h). All take 8-bit images.

namespace rangemap {

/// A 3-channel image with its first and third channels swapped (RGB to BGR and back).
cv::Mat swapRedAndBlue(const cv::Mat& image);

/// BGR of a BGRA image (the alpha dropped) or of a grey one (the grey copied to each channel).
cv::Mat bgrOf(const cv::Mat& image);

/// The grey of a BGR or BGRA image: ITU-R BT.601's weights in 15-bit fixed point, as cvtColor.
cv::Mat greyOf(const cv::Mat& image);

}  // namespace rangemap
