#include <rangemap/observation/ObservationRotatingScan.h>

#include <cmath>
#include <stdexcept>

namespace rangemap {

bool ObservationRotatingScan::canProject() const {
  const auto pixels = rangeImage.size();
  return (pixels > 0 && organizedPoints.rows() == pixels) || rangeImage.rows() == 1 || pixels == 0;
}

Observation3DRangeScan ObservationRotatingScan::toRangeScan3D() const {
  if (!canProject()) {
    throw std::logic_error("ObservationRotatingScan: " + std::to_string(rangeImage.rows()) +
                           " rings and no organised points: the rings' elevations are unknown");
  }
  const auto rows = rangeImage.rows(), cols = rangeImage.cols();
  const std::size_t n = static_cast<std::size_t>(rows * cols);
  Observation3DRangeScan out = Observation3DRangeScan::ofSensorPoints(n, sensorPose, timestamp, sensorLabel, static_cast<float>(maxRange));
  const bool organised = organizedPoints.rows() == rangeImage.size() && n > 0;
  const double step = cols > 0 ? azimuthSpan / double(cols) : 0.0;
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index c = 0; c < cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r * cols + c);
      Eigen::Vector3f p = Eigen::Vector3f::Zero();
      if (rangeImage(r, c) != 0) {
        if (organised) {
          p = organizedPoints.row(Eigen::Index(i)).transpose();
        } else {
          const double range = rangeImage(r, c) * rangeResolution, theta = startAzimuth + double(c) * step;
          p = Eigen::Vector3d(range * std::cos(theta), range * std::sin(theta), 0.0).cast<float>();
        }
      }
      out.points3D_x[i] = p.x(), out.points3D_y[i] = p.y(), out.points3D_z[i] = p.z();
    }
  }
  if (intensityImage.size() == rangeImage.size() && n > 0) {
    out.points3D_intensity.assign(intensityImage.data(), intensityImage.data() + n);
  }
  return out;
}

}  // namespace rangemap
