#pragma once

#include <opencv2/core/mat.hpp>

#include <string>

// OpenCV imgproc's half of the PNG previews (PreviewPng.h) lives in a module of its own
// (librangemap_preview.so), loaded on the first preview drawn: linked into every program,
// imgproc's relocations and the interpolation tables its static initialiser fills would be paid
// by programs that never draw (bench/TIME-SPLIT.md has the start-up measured by hand).
// This is the interface between the two halves: OpenCV core's types, which both link.

namespace rangemap::io::detail {

struct PreviewModuleApi {
  int version;
  /// `grey` (8 bit) through OpenCV's turbo colour map into a BGR image.
  void (*colourMap)(const cv::Mat& grey, cv::Mat& bgr);
  /// `image` drawn `scale` pixels a pixel (nearest neighbour).
  void (*enlarge)(const cv::Mat& image, int scale, cv::Mat& out);
  /// Black, `thickness` pixels wide.
  void (*line)(cv::Mat& image, cv::Point a, cv::Point b, int thickness);
  /// A red one-pixel frame.
  void (*frame)(cv::Mat& image, cv::Rect box);
  /// Black anti-aliased Hershey simplex text, its baseline's left end at `at`.
  void (*text)(cv::Mat& image, const char* text, cv::Point at, double scale);
};

inline constexpr int kPreviewModuleVersion = 1;

/// The module's one exported symbol.
inline constexpr const char* kPreviewModuleEntry = "rangemap_preview_module";

/// The loaded module; throws FileError naming `path` (the preview at hand) when it cannot be
/// found or loaded (where it looks: ModuleLoader.h; $RANGEMAP_PREVIEW_MODULE may name it).
const PreviewModuleApi& previewModule(const std::string& path);

}  // namespace rangemap::io::detail
