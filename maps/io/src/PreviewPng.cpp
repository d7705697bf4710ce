#include <rangemap/maps/io/PreviewPng.h>

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>
#include <rangemap/files/ImageFiles.h>

#include "PreviewModule.h"

#include <cmath>
#include <cstdio>

namespace rangemap::io {
namespace {

// Previews larger than this a side are refused: a bad resolution would allocate gigabytes.
constexpr int kMaxSide = 16384;

void checkSize(const std::string& path, double w, double h) {
  if (!(w >= 1 && h >= 1 && w <= kMaxSide && h <= kMaxSide)) {
    throw FileError(path, "preview of " + std::to_string(long(w)) + "x" + std::to_string(long(h)) +
                              " pixels is empty or larger than " + std::to_string(kMaxSide) + " a side");
  }
}

/// A bar of a round length (1, 2, 5 × 10^k metres) about a fifth of the image wide, bottom left.
void drawScaleBar(const detail::PreviewModuleApi& draw, cv::Mat& img, double metres_per_pixel, int margin) {
  const double target = img.cols * metres_per_pixel / 5;
  const double base = std::pow(10.0, std::floor(std::log10(target)));
  double length = base;
  for (double m : {2.0, 5.0, 10.0}) {
    if (base * m <= target) length = base * m;
  }
  const int px = std::max(1, int(std::lround(length / metres_per_pixel)));
  const cv::Point a(margin, img.rows - margin), b(margin + px, img.rows - margin);
  draw.line(img, a, b, 3);
  char label[32];
  std::snprintf(label, sizeof label, length >= 1 ? "%.0f m" : "%.2g m", length);
  draw.text(img, label, cv::Point(margin, img.rows - margin - 8), 0.5);
}

void writePng(const cv::Mat& img, const std::string& path) {
  writeFileAtomically(path, encodePng(img));
}

}  // namespace

void writeTopViewPng(const MapCloud& occupied, double resolution, const std::string& path) {
  if (occupied.points.empty()) throw FileError(path, "nothing to draw: no occupied voxels");
  Eigen::Vector3f lo = occupied.points.front(), hi = lo;
  for (const auto& p : occupied.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const int margin = 40;
  const double w = std::ceil((hi.x() - lo.x()) / resolution) + 1, h = std::ceil((hi.y() - lo.y()) / resolution) + 1;
  checkSize(path, w, h);
  const detail::PreviewModuleApi& draw = detail::previewModule(path);
  // Highest occupied voxel per column.
  cv::Mat top(int(h), int(w), CV_32FC1, cv::Scalar(-INFINITY));
  for (const auto& p : occupied.points) {
    // Voxel centres are whole multiples of the resolution apart: round, never truncate.
    const int c = int(std::lround((p.x() - lo.x()) / resolution));
    const int r = int(h) - 1 - int(std::lround((p.y() - lo.y()) / resolution));
    float& z = top.at<float>(std::clamp(r, 0, top.rows - 1), std::clamp(c, 0, top.cols - 1));
    z = std::max(z, p.z());
  }
  const float zspan = std::max(hi.z() - lo.z(), 1e-6f);
  cv::Mat grey(top.size(), CV_8UC1), mask(top.size(), CV_8UC1);
  for (int r = 0; r < top.rows; ++r) {
    for (int c = 0; c < top.cols; ++c) {
      const float z = top.at<float>(r, c);
      mask.at<std::uint8_t>(r, c) = std::isfinite(z) ? 255 : 0;
      grey.at<std::uint8_t>(r, c) = std::isfinite(z) ? std::uint8_t(std::lround(255.0f * (z - lo.z()) / zspan)) : 0;
    }
  }
  cv::Mat coloured;
  draw.colourMap(grey, coloured);
  // Small maps are drawn with several pixels per voxel so that the preview is readable.
  const int scale = std::clamp(800 / std::max(top.cols, top.rows), 1, 16);
  draw.enlarge(coloured, scale, coloured);
  draw.enlarge(mask, scale, mask);
  const int width = std::max(coloured.cols + 2 * margin, 420);
  cv::Mat canvas(coloured.rows + 2 * margin, width, CV_8UC3, cv::Scalar(255, 255, 255));
  coloured.copyTo(canvas(cv::Rect(margin, margin, coloured.cols, coloured.rows)), mask);
  drawScaleBar(draw, canvas, resolution / scale, margin / 2);
  char legend[96];
  std::snprintf(legend, sizeof legend, "top view, height %.2f m (blue) to %.2f m (red)", double(lo.z() + occupied.origin.z()),
                double(hi.z() + occupied.origin.z()));
  draw.text(canvas, legend, cv::Point(margin / 2, margin / 2), 0.45);
  writePng(canvas, path);
}

void writeSlicePng(const std::function<Occupancy(const Eigen::Vector3d&)>& state, const Eigen::Vector2d& min,
                   const Eigen::Vector2d& max, double z, double resolution, const std::string& path) {
  const double w = std::ceil((max.x() - min.x()) / resolution), h = std::ceil((max.y() - min.y()) / resolution);
  checkSize(path, w, h);
  const detail::PreviewModuleApi& draw = detail::previewModule(path);
  const int margin = 40;
  cv::Mat canvas(int(h) + 2 * margin, int(w) + 2 * margin, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int r = 0; r < int(h); ++r) {
    for (int c = 0; c < int(w); ++c) {
      const Eigen::Vector3d p(min.x() + (c + 0.5) * resolution, max.y() - (r + 0.5) * resolution, z);
      const Occupancy s = state(p);
      const std::uint8_t v = s == Occupancy::occupied ? 0 : (s == Occupancy::free ? 255 : 160);
      canvas.at<cv::Vec3b>(margin + r, margin + c) = cv::Vec3b(v, v, v);
    }
  }
  draw.frame(canvas, cv::Rect(margin - 1, margin - 1, int(w) + 2, int(h) + 2));
  drawScaleBar(draw, canvas, resolution, margin / 2);
  char title[64];
  std::snprintf(title, sizeof title, "slice z = %.2f m (black occupied, grey unknown)", z);
  draw.text(canvas, title, cv::Point(margin / 2, margin / 2), 0.45);
  writePng(canvas, path);
}

}  // namespace rangemap::io
