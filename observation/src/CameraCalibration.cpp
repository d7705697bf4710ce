#include <rangemap/observation/Observation3DRangeScan.h>

#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace rangemap {
namespace {

// MRPT samples every 15th row and column (CALIB_DECIMAT).
constexpr unsigned kDecimation = 15;

/// A cloud point in the camera's optical frame and the pixel it was measured at.
struct CalibSample {
  Eigen::Vector3d optical;
  double col, row;
};

/// Parameters x = [fx, fy, cx, cy, k1, k2, p1, p2]: the predicted pixel of an optical-frame
/// point with the standard plumb-bob model (the inverse of undistortPlumbBob with k3 = 0).
Eigen::Vector2d projectPlumbBob(const Eigen::VectorXd& x, const Eigen::Vector3d& P) {
  const double xp = P.x() / P.z(), yp = P.y() / P.z();
  const double r2 = xp * xp + yp * yp;
  const double radial = 1 + x[4] * r2 + x[5] * r2 * r2;
  const double xd = xp * radial + 2 * x[6] * xp * yp + x[7] * (r2 + 2 * xp * xp);
  const double yd = yp * radial + x[6] * (r2 + 2 * yp * yp) + 2 * x[7] * xp * yp;
  return {x[2] + x[0] * xd, x[3] + x[1] * yd};
}

struct ReprojectionResidual {
  using Scalar = double;
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };

  const std::vector<CalibSample>* samples;
  int inputs() const { return 8; }
  int values() const { return static_cast<int>(2 * samples->size()); }

  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& fvec) const {
    for (std::size_t i = 0; i < samples->size(); ++i) {
      const CalibSample& s = (*samples)[i];
      const Eigen::Vector2d uv = projectPlumbBob(x, s.optical);
      fvec[static_cast<Eigen::Index>(2 * i)] = s.col - uv.x();
      fvec[static_cast<Eigen::Index>(2 * i + 1)] = s.row - uv.y();
    }
    return 0;
  }
};

void addSample(std::vector<CalibSample>& out, const Observation3DRangeScan& obs, std::size_t i,
               unsigned r, unsigned c, double offset) {
  const double x = obs.points3D_x[i], y = obs.points3D_y[i], z = obs.points3D_z[i];
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return;
  if (x == 0 && y == 0 && z == 0) return;
  // Sensor frame (+X forward, +Y left, +Z up) to optical frame (x right, y down, z forward).
  const Eigen::Vector3d optical(-y, -z, x + offset);
  if (optical.z() <= 0) return;
  out.push_back({optical, static_cast<double>(c), static_cast<double>(r)});
}

std::vector<CalibSample> collectSamples(const Observation3DRangeScan& obs, double offset) {
  const auto W = static_cast<std::size_t>(obs.rangeImage.cols());
  const auto H = static_cast<std::size_t>(obs.rangeImage.rows());
  const std::size_t n = obs.points3D_x.size();
  std::vector<CalibSample> samples;
  if (n == W * H) {
    for (std::size_t r = 0; r < H; r += kDecimation) {
      for (std::size_t c = 0; c < W; c += kDecimation) {
        addSample(samples, obs, r * W + c, static_cast<unsigned>(r), static_cast<unsigned>(c), offset);
      }
    }
  } else if (obs.points3D_idxs_x.size() == n && obs.points3D_idxs_y.size() == n) {
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned r = obs.points3D_idxs_y[i], c = obs.points3D_idxs_x[i];
      if (r % kDecimation == 0 && c % kDecimation == 0) addSample(samples, obs, i, r, c, offset);
    }
  } else {
    throw std::invalid_argument(
        "recoverCameraCalibrationParameters: the cloud is neither organised (W·H points) nor has "
        "pixel indices");
  }
  return samples;
}

}  // namespace

double Observation3DRangeScan::recoverCameraCalibrationParameters(const Observation3DRangeScan& in_obs,
                                                                  TCamera& out_camParams,
                                                                  const double camera_offset) {
  if (!in_obs.hasRangeImage || !in_obs.hasPoints3D) {
    throw std::invalid_argument("recoverCameraCalibrationParameters: needs a range image and 3D points");
  }
  in_obs.load();
  const std::vector<CalibSample> samples = collectSamples(in_obs, camera_offset);
  if (samples.size() < 8) {
    throw std::invalid_argument("recoverCameraCalibrationParameters: only " +
                                std::to_string(samples.size()) + " usable points (need ≥ 8)");
  }
  const auto W = static_cast<std::uint32_t>(in_obs.rangeImage.cols());
  const auto H = static_cast<std::uint32_t>(in_obs.rangeImage.rows());

  // MRPT's starting point: fx = fy = 250, principal point at the image centre, no distortion.
  Eigen::VectorXd x(8);
  x << 250, 250, W >> 1, H >> 1, 0, 0, 0, 0;
  ReprojectionResidual residual{&samples};
  Eigen::NumericalDiff<ReprojectionResidual> numeric(residual);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<ReprojectionResidual>, double> lm(numeric);
  lm.parameters.maxfev = 4000;
  lm.parameters.xtol = 1e-12;
  lm.parameters.ftol = 1e-12;
  lm.minimize(x);

  out_camParams.ncols = W;
  out_camParams.nrows = H;
  out_camParams.fx = x[0];
  out_camParams.fy = x[1];
  out_camParams.cx = x[2];
  out_camParams.cy = x[3];
  out_camParams.dist = {x[4], x[5], x[6], x[7], 0, 0, 0, 0};
  out_camParams.distortion = DistortionModel::plumb_bob;
  out_camParams.focalLengthMeters = camera_offset;  // MRPT reuses this field for the offset

  Eigen::VectorXd fvec(residual.values());
  residual(x, fvec);
  double sum = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    sum += std::hypot(fvec[static_cast<Eigen::Index>(2 * i)], fvec[static_cast<Eigen::Index>(2 * i + 1)]);
  }
  return sum / static_cast<double>(samples.size());
}

}  // namespace rangemap
