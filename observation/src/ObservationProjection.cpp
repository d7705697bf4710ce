#include <rangemap/observation/DepthProjection.h>
#include <rangemap/observation/IntensityColourSampler.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <stdexcept>

namespace rangemap {
namespace {
constexpr RGB8 kWhite{255, 255, 255};

void checkMasks(const ProjectionOptions& o, const RangeImage& range) {
  for (const RangeImage* mask : {o.range_mask_min, o.range_mask_max}) {
    if (mask && (mask->rows() != range.rows() || mask->cols() != range.cols())) {
      throw std::invalid_argument("project3DPointsFromDepthImage: a range mask's size differs from the range image's");
    }
  }
  if (o.decimation < 1 || o.decimation > 255) throw std::invalid_argument("project3DPointsFromDepthImage: decimation must be in [1, 255]");
  if (range.rows() % o.decimation != 0 || range.cols() % o.decimation != 0) {
    throw std::invalid_argument("project3DPointsFromDepthImage: the image's size is not a multiple of the decimation");
  }
}

}  // namespace

bool ProjectionOptions::passesRangeMasks(Eigen::Index r, Eigen::Index c, float D) const {
  if (!(D > 0.0f)) return false;
  const float lo = range_mask_min ? (*range_mask_min)(r, c) : 0.0f, hi = range_mask_max ? (*range_mask_max)(r, c) : 0.0f;
  const bool above = lo == 0.0f || D >= lo, below = hi == 0.0f || D <= hi;
  // Where both limits are set, the band is kept or cut out; otherwise each limit on its own.
  if (lo != 0.0f && hi != 0.0f) return range_check_between ? above && below : !(above && below);
  return above && below;
}

/// The projection with MRPT's decimation, organised output and range masks (the slow general
/// path; the plain case goes to the vector kernels).
void Observation3DRangeScan::projectWithMrptOptions(const ProjectionOptions& o) {
  checkMasks(o, rangeImage);
  const int d = o.decimation;
  const Eigen::Index rows = rangeImage.rows() / d, cols = rangeImage.cols() / d;
  resizePoints3DVectors(static_cast<std::size_t>(rows * cols));
  std::size_t n = 0;
  for (Eigen::Index br = 0; br < rows; ++br) {
    for (Eigen::Index bc = 0; bc < cols; ++bc) {
      float nearest = 0.0f;  // the block's smallest range passing the filters
      for (Eigen::Index r = br * d; r < (br + 1) * d; ++r) {
        for (Eigen::Index c = bc * d; c < (bc + 1) * d; ++c) {
          const float D = rangeImage(r, c);
          if (!o.passesRangeMasks(r, c, D)) {
            if (o.mark_invalid_ranges) rangeImage(r, c) = 0.0f;
            continue;
          }
          if (nearest == 0.0f || D < nearest) nearest = D;
        }
      }
      if (nearest == 0.0f && !o.make_organized) continue;
      const int r = int(br * d + d / 2), c = int(bc * d + d / 2);
      const Eigen::Vector3f p = nearest * pixelDirection(cameraParams, r, c, range_is_depth);
      points3D_x[n] = p.x(), points3D_y[n] = p.y(), points3D_z[n] = p.z();
      points3D_idxs_x[n] = static_cast<std::uint16_t>(c), points3D_idxs_y[n] = static_cast<std::uint16_t>(r);
      ++n;
    }
  }
  resizePoints3DVectors(n);
}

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
  if (options.isPlain()) {
    resizePoints3DVectors(static_cast<std::size_t>(rangeImage.size()));
    const PointArrays out{points3D_x.data(), points3D_y.data(), points3D_z.data(),
                          points3D_idxs_x.data(), points3D_idxs_y.data()};
    const std::size_t n = projectRangeImage(rangeImage, cameraParams, range_is_depth, options.use_lut, out);
    resizePoints3DVectors(n);
  } else {
    projectWithMrptOptions(options);
  }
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
