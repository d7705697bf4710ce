#include <rangemap/observation/Observation2DRangeScan.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rangemap {

void Observation2DRangeScan::resizeScan(std::size_t n) {
  scan.resize(n, 0.0f);
  validRange.resize(n, 0);
  if (hasIntensity()) intensity.resize(n, 0);
}

bool Observation2DRangeScan::isValidRay(std::size_t i) const {
  return i < scan.size() && i < validRange.size() && validRange[i] != 0 && std::isfinite(scan[i]) && scan[i] > 0.0f;
}

double Observation2DRangeScan::getScanAngle(std::size_t i) const {
  const std::size_t n = scan.size();
  const double step = n > 1 ? double(aperture) / double(n - 1) : 0.0;
  return rightToLeft ? -0.5 * double(aperture) + double(i) * step : 0.5 * double(aperture) - double(i) * step;
}

std::vector<float> Observation2DRangeScan::freeRayLengths(const NoReturnRays& no_return) const {
  std::vector<float> lengths(scan.size(), 0.0f);
  if (!no_return.as_free_space) return lengths;
  const float limit = no_return.max_distance > 0.0f ? no_return.max_distance : maxRange;
  float last_valid = limit;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (isValidRay(i)) {
      last_valid = scan[i];
    } else {
      lengths[i] = std::min(limit, 0.5f * last_valid);
    }
  }
  return lengths;
}

Observation3DRangeScan Observation2DRangeScan::toRangeScan3D(const NoReturnRays& no_return) const {
  const std::size_t n = scan.size();
  Observation3DRangeScan out = Observation3DRangeScan::ofSensorPoints(n, sensorPose, timestamp, sensorLabel, maxRange);
  // MRPT's look-up table starts at ∓aperture/2 and adds ±dA once per ray, in double.
  const double step = n > 1 ? double(aperture) / double(n - 1) : 0.0;
  double angle = rightToLeft ? -0.5 * double(aperture) : 0.5 * double(aperture);
  const std::vector<float> free_lengths = freeRayLengths(no_return);
  for (std::size_t i = 0; i < n; ++i, angle += rightToLeft ? step : -step) {
    if (!isValidRay(i)) {
      out.points3D_x[i] = out.points3D_y[i] = out.points3D_z[i] = 0.0f;
      if (free_lengths[i] > 0.0f) {
        out.freeRayEnds.emplace_back(free_lengths[i] * static_cast<float>(std::cos(angle)),
                                     free_lengths[i] * static_cast<float>(std::sin(angle)), 0.0f);
      }
      continue;
    }
    out.points3D_x[i] = scan[i] * static_cast<float>(std::cos(angle));
    out.points3D_y[i] = scan[i] * static_cast<float>(std::sin(angle));
    out.points3D_z[i] = 0.0f;
  }
  if (hasIntensity()) out.points3D_intensity.assign(intensity.begin(), intensity.end());
  out.stdError = stdError;
  return out;
}

namespace {

/// The empty virtual scan: its rays over the camera's horizontal field of view (twice the wider
/// half), all invalid at 2·maxRange.
Observation2DRangeScan emptyVirtualScan(const Observation3DRangeScan& obs, const Points3DTo2DScanOptions& options) {
  const double cx = obs.cameraParams.cx, fx = obs.cameraParams.fx;
  const double cols = double(obs.rangeImage.cols());
  const double fov = 2.0 * std::max(std::atan2(cx, fx), std::atan2(cols - 1 - cx, fx));
  const auto rays = static_cast<std::size_t>(cols * options.oversampling_ratio);
  Observation2DRangeScan out;
  out.sensorLabel = options.sensorLabel.empty() ? obs.sensorLabel : options.sensorLabel;
  out.timestamp = obs.timestamp;
  out.aperture = static_cast<float>(fov);
  out.maxRange = obs.maxRange;
  out.sensorPose = options.use_origin_sensor_pose ? Pose3D() : obs.sensorPose;
  out.rightToLeft = options.use_origin_sensor_pose;
  out.scan.assign(rays, 2.0f * obs.maxRange);
  out.validRange.assign(rays, 0);
  return out;
}

/// Each ray the nearest depth along its image column within the vertical field of view.
void scanByColumns(const Observation3DRangeScan& obs, const Points3DTo2DScanOptions& options, const ProjectionOptions& masks,
                   Observation2DRangeScan& out) {
  const RangeImage& range = obs.rangeImage;
  const Eigen::Index rows = range.rows(), cols = range.cols();
  const double cx = obs.cameraParams.cx, cy = obs.cameraParams.cy, fx = obs.cameraParams.fx, fy = obs.cameraParams.fy;
  const float tan_min = static_cast<float>(-std::tan(std::abs(options.angle_inf)));
  const float tan_max = static_cast<float>(std::tan(std::abs(options.angle_sup)));
  std::vector<float> row_tan(static_cast<std::size_t>(rows));
  for (Eigen::Index r = 0; r < rows; ++r) row_tan[std::size_t(r)] = static_cast<float>((cy - double(r)) / fy);
  const std::size_t rays = out.scan.size();
  const double fov = double(out.aperture);
  const double step = rays > 1 ? fov / double(rays - 1) : 0.0;
  double angle = -0.5 * fov;
  for (std::size_t i = 0; i < rays; ++i, angle += step) {
    const double tan_angle = std::tan(angle);
    const Eigen::Index c = std::min<Eigen::Index>(static_cast<Eigen::Index>(std::max(0.0, cx + fx * tan_angle)), cols - 1);
    bool any = false;
    float nearest = out.maxRange;
    for (Eigen::Index r = 0; r < rows; ++r) {
      const float D = range(r, c);
      if (!masks.passesRangeMasks(r, c, D)) continue;
      const float slope = row_tan[std::size_t(r)] * D;
      if (slope > tan_min && slope < tan_max) {
        any = true;
        nearest = std::min(nearest, D);
      }
    }
    if (!any) continue;
    out.validRange[i] = 1;
    out.scan[i] = static_cast<float>(nearest * std::sqrt(1.0 + tan_angle * tan_angle));
  }
}

/// Each projected point, in the robot frame (float, as MRPT poses projected points), into the
/// ray nearest its bearing from the origin (as MRPT 2.5.8 bins them: checked ray for ray).
void scanFromTheOrigin(const Observation3DRangeScan& obs, const Points3DTo2DScanOptions& options, const ProjectionOptions& masks,
                       Observation2DRangeScan& out) {
  Observation3DRangeScan projected = obs;
  ProjectionOptions projection;
  projection.range_mask_min = masks.range_mask_min;
  projection.range_mask_max = masks.range_mask_max;
  projection.range_check_between = masks.range_check_between;
  projected.project3DPointsFromDepthImage(projection);
  const Eigen::Matrix3f R = obs.sensorPose.rotation().cast<float>();
  const Eigen::Vector3f t = obs.sensorPose.translation().cast<float>();
  const std::size_t rays = out.scan.size();
  const double step = double(out.aperture) / double(rays - 1), first = -0.5 * double(out.aperture);
  for (std::size_t k = 0; k < projected.points3D_x.size(); ++k) {
    const Eigen::Vector3f p = R * Eigen::Vector3f(projected.points3D_x[k], projected.points3D_y[k], projected.points3D_z[k]) + t;
    if (p.z() < options.z_min || p.z() > options.z_max) continue;
    const double bin = std::floor((std::atan2(double(p.y()), double(p.x())) - first) / step + 0.5);
    if (!(bin >= 0.0 && bin < double(rays))) continue;  // NaN too
    const auto i = static_cast<long long>(bin);
    const float r = std::hypot(p.x(), p.y());
    out.scan[std::size_t(i)] = std::min(out.scan[std::size_t(i)], r);
    out.validRange[std::size_t(i)] = 1;
  }
}

}  // namespace

Observation2DRangeScan convertTo2DScan(const Observation3DRangeScan& obs, const Points3DTo2DScanOptions& options,
                                       const ProjectionOptions& masks) {
  if (!obs.hasRangeImage) throw std::logic_error("convertTo2DScan: the observation has no range image");
  if (!obs.cameraParams.isValid()) {
    throw std::invalid_argument("convertTo2DScan: cameraParams cannot give ray directions (fx and fy must be non-zero, "
                                "every parameter finite)");
  }
  const double least_ratio = options.use_origin_sensor_pose ? 0.0 : 1.0;
  // 64 rays a column at most: a ratio beyond that only allocates (1e12 would ask for terabytes).
  if (!(options.oversampling_ratio > least_ratio && options.oversampling_ratio <= 64.0)) {
    throw std::invalid_argument("convertTo2DScan: oversampling_ratio must be > " + std::to_string(int(least_ratio)) +
                                " and at most 64, got " + std::to_string(options.oversampling_ratio));
  }
  Observation2DRangeScan out = emptyVirtualScan(obs, options);
  if (out.scan.size() < 2) throw std::invalid_argument("convertTo2DScan: the virtual scan would have fewer than 2 rays");
  if (options.use_origin_sensor_pose) {
    scanFromTheOrigin(obs, options, masks, out);
  } else {
    scanByColumns(obs, options, masks, out);
  }
  return out;
}

}  // namespace rangemap
