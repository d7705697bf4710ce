#include <rangemap/observation/DepthProjection.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <stdexcept>

namespace rangemap {
namespace {

constexpr RGB8 kWhite{255, 255, 255};

RGB8 pixelColour(const cv::Mat& img, int r, int c) {
  switch (img.type()) {
    case CV_8UC1: {
      const auto g = img.at<std::uint8_t>(r, c);
      return {g, g, g};
    }
    case CV_16UC1: {
      const auto g = static_cast<std::uint8_t>(img.at<std::uint16_t>(r, c) >> 8);
      return {g, g, g};
    }
    case CV_8UC3: {
      const auto& p = img.at<cv::Vec3b>(r, c);
      return {p[2], p[1], p[0]};
    }
    case CV_8UC4: {
      const auto& p = img.at<cv::Vec4b>(r, c);
      return {p[2], p[1], p[0]};
    }
    default:
      throw std::invalid_argument("intensityImage: unsupported pixel type " + std::to_string(img.type()));
  }
}

bool inside(const cv::Mat& img, long r, long c) {
  return r >= 0 && c >= 0 && r < img.rows && c < img.cols;
}

}  // namespace

void Observation3DRangeScan::project3DPointsFromDepthImage(bool PROJ3D_USE_LUT) {
  ProjectionOptions options;
  options.use_lut = PROJ3D_USE_LUT;
  project3DPointsFromDepthImage(options);
}

void Observation3DRangeScan::project3DPointsFromDepthImage(const ProjectionOptions& options) {
  if (!hasRangeImage) throw std::logic_error("project3DPointsFromDepthImage: no range image");
  load();
  checkProjectable(cameraParams, rangeImage.cols(), rangeImage.rows());
  points3D_rgb.clear();
  points3D_intensity.clear();
  resizePoints3DVectors(static_cast<std::size_t>(rangeImage.size()));
  const PointArrays out{points3D_x.data(), points3D_y.data(), points3D_z.data(),
                        points3D_idxs_x.data(), points3D_idxs_y.data()};
  const std::size_t n = projectRangeImage(rangeImage, cameraParams, range_is_depth, options.use_lut, out);
  resizePoints3DVectors(n);
  hasPoints3D = true;
  if (options.compute_colour && hasIntensityImage) computePointColours(options.only_points_with_colour);
}

void Observation3DRangeScan::computePointColours(bool only_points_with_colour) {
  if (!hasIntensityImage || intensityImage.empty()) {
    throw std::logic_error("computePointColours: no intensity image");
  }
  load();
  const std::size_t n = points3D_x.size();
  const bool same_pixel = doDepthAndIntensityCamerasCoincide() && points3D_idxs_x.size() == n;
  const Pose3D depth_in_intensity = relativePoseIntensityWRTDepth.inverse();
  const TCamera& ci = cameraParamsIntensity;
  if (!same_pixel && !ci.isValid()) {
    throw std::invalid_argument("computePointColours: cameraParamsIntensity is not set");
  }
  points3D_rgb.assign(n, kWhite);
  std::vector<bool> keep(only_points_with_colour ? n : 0, true);
  for (std::size_t i = 0; i < n; ++i) {
    long r = -1, c = -1;
    if (same_pixel) {
      r = points3D_idxs_y[i];
      c = points3D_idxs_x[i];
    } else {
      const Eigen::Vector3d p = depth_in_intensity.composePoint(
          Eigen::Vector3d(points3D_x[i], points3D_y[i], points3D_z[i]));
      if (p.z() > 0) {
        c = std::lround(ci.cx + ci.fx * p.x() / p.z());
        r = std::lround(ci.cy + ci.fy * p.y() / p.z());
      }
    }
    if (inside(intensityImage, r, c)) {
      points3D_rgb[i] = pixelColour(intensityImage, static_cast<int>(r), static_cast<int>(c));
    } else if (only_points_with_colour) {
      keep[i] = false;
    }
  }
  if (!only_points_with_colour) return;
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    points3D_x[m] = points3D_x[i];
    points3D_y[m] = points3D_y[i];
    points3D_z[m] = points3D_z[i];
    points3D_idxs_x[m] = points3D_idxs_x[i];
    points3D_idxs_y[m] = points3D_idxs_y[i];
    points3D_rgb[m] = points3D_rgb[i];
    if (!points3D_intensity.empty()) points3D_intensity[m] = points3D_intensity[i];
    ++m;
  }
  resizePoints3DVectors(m);
}

}  // namespace rangemap
