#include <rangemap/observation/Observation2DRangeScan.h>

#include <cmath>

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

Observation3DRangeScan Observation2DRangeScan::toRangeScan3D() const {
  Observation3DRangeScan out;
  const std::size_t n = scan.size();
  out.resizePoints3DVectors(n);
  out.points3D_idxs_x.clear();  // not from pixels
  out.points3D_idxs_y.clear();
  // MRPT's look-up table starts at ∓aperture/2 and adds ±dA once per ray, in double.
  const double step = n > 1 ? double(aperture) / double(n - 1) : 0.0;
  double angle = rightToLeft ? -0.5 * double(aperture) : 0.5 * double(aperture);
  for (std::size_t i = 0; i < n; ++i, angle += rightToLeft ? step : -step) {
    if (!isValidRay(i)) {
      out.points3D_x[i] = out.points3D_y[i] = out.points3D_z[i] = 0.0f;
      continue;
    }
    out.points3D_x[i] = scan[i] * static_cast<float>(std::cos(angle));
    out.points3D_y[i] = scan[i] * static_cast<float>(std::sin(angle));
    out.points3D_z[i] = 0.0f;
  }
  if (hasIntensity()) out.points3D_intensity.assign(intensity.begin(), intensity.end());
  out.hasPoints3D = true;
  out.hasRangeImage = false;
  out.maxRange = maxRange;
  out.sensorPose = sensorPose;
  out.stdError = stdError;
  out.timestamp = timestamp;
  out.sensorLabel = sensorLabel;
  return out;
}

}  // namespace rangemap
