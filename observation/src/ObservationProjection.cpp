#include <rangemap/observation/DepthProjection.h>
#include <rangemap/observation/IntensityColourSampler.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <stdexcept>

namespace rangemap {
namespace {
constexpr RGB8 kWhite{255, 255, 255};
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
  load();
  const IntensityColourSampler sample(*this);
  const std::size_t n = points3D_x.size();
  const bool indexed = points3D_idxs_x.size() == n && points3D_idxs_y.size() == n;
  points3D_rgb.assign(n, kWhite);
  std::vector<bool> keep(only_points_with_colour ? n : 0, true);
  for (std::size_t i = 0; i < n; ++i) {
    const auto colour = sample(Eigen::Vector3f(points3D_x[i], points3D_y[i], points3D_z[i]),
                               indexed ? points3D_idxs_y[i] : -1, indexed ? points3D_idxs_x[i] : -1);
    if (colour) {
      points3D_rgb[i] = *colour;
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
