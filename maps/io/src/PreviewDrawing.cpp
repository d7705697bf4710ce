#include "PreviewModule.h"

#include <opencv2/imgproc.hpp>

// The module's side of PreviewModule.h: OpenCV imgproc's calls, nothing of rangemap.

namespace rangemap::io::detail {
namespace {

void colourMap(const cv::Mat& grey, cv::Mat& bgr) { cv::applyColorMap(grey, bgr, cv::COLORMAP_TURBO); }

void enlarge(const cv::Mat& image, int scale, cv::Mat& out) {
  cv::resize(image, out, cv::Size(), scale, scale, cv::INTER_NEAREST);
}

void line(cv::Mat& image, cv::Point a, cv::Point b, int thickness) {
  cv::line(image, a, b, cv::Scalar(0, 0, 0), thickness);
}

void frame(cv::Mat& image, cv::Rect box) { cv::rectangle(image, box, cv::Scalar(0, 0, 255), 1); }

void text(cv::Mat& image, const char* text, cv::Point at, double scale) {
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

constexpr PreviewModuleApi kApi{kPreviewModuleVersion, colourMap, enlarge, line, frame, text};

}  // namespace
}  // namespace rangemap::io::detail

extern "C" __attribute__((visibility("default"))) const rangemap::io::detail::PreviewModuleApi* rangemap_preview_module() {
  return &rangemap::io::detail::kApi;
}
