#include <rangemap/core/Pose3D.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace rangemap {
namespace {

Eigen::Matrix3d rotationFromYawPitchRoll(double yaw, double pitch, double roll) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

void checkRotation(const Eigen::Matrix3d& R) {
  if (!R.allFinite()) throw std::invalid_argument("Pose3D: rotation has non-finite entries");
  const double orthogonality = (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality > 1e-6 || R.determinant() < 0) {
    throw std::invalid_argument("Pose3D: matrix is not a proper rotation (|R·Rᵀ − I| = " +
                                std::to_string(orthogonality) + ")");
  }
}

void checkTranslation(const Eigen::Vector3d& t) {
  if (!t.allFinite()) throw std::invalid_argument("Pose3D: translation has non-finite entries");
}

}  // namespace

Pose3D::Pose3D() : t_(Eigen::Vector3d::Zero()), R_(Eigen::Matrix3d::Identity()) {}

Pose3D::Pose3D(double x, double y, double z, double yaw, double pitch, double roll)
    : t_(x, y, z), R_(rotationFromYawPitchRoll(yaw, pitch, roll)) {
  checkTranslation(t_);
  if (!R_.allFinite()) throw std::invalid_argument("Pose3D: non-finite yaw, pitch or roll");
}

Pose3D::Pose3D(const Eigen::Vector3d& translation, const Eigen::Matrix3d& rotation)
    : t_(translation), R_(rotation) {
  checkTranslation(t_);
  checkRotation(R_);
}

Pose3D::Pose3D(const Eigen::Isometry3d& T) : Pose3D(T.translation(), T.linear()) {}

Pose3D::Pose3D(const TPose3D& p) : Pose3D(p.x, p.y, p.z, p.yaw, p.pitch, p.roll) {}

Pose3D Pose3D::FromQuaternion(const Eigen::Vector3d& translation, const Eigen::Quaterniond& q) {
  const double n = q.norm();
  if (!std::isfinite(n) || n < 1e-12) {
    throw std::invalid_argument("Pose3D: quaternion is zero or not finite");
  }
  return Pose3D(translation, q.normalized().toRotationMatrix());
}

Pose3D Pose3D::FromQuaternion(double x, double y, double z, double qw, double qx, double qy,
                              double qz) {
  return FromQuaternion(Eigen::Vector3d(x, y, z), Eigen::Quaterniond(qw, qx, qy, qz));
}

Pose3D Pose3D::FromTranslationAndRowMajorRotation(const double v[12]) {
  Eigen::Matrix3d R;
  R << v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11];
  return Pose3D(Eigen::Vector3d(v[0], v[1], v[2]), R);
}

Pose3D Pose3D::FromDegrees(double x, double y, double z, double yaw_deg, double pitch_deg,
                           double roll_deg) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  return Pose3D(x, y, z, yaw_deg * kDeg, pitch_deg * kDeg, roll_deg * kDeg);
}

void Pose3D::getYawPitchRoll(double& yaw, double& pitch, double& roll) const {
  pitch = std::atan2(-R_(2, 0), std::hypot(R_(0, 0), R_(1, 0)));
  // At pitch = ±90° yaw and roll turn about the same axis; only their difference (or sum) is
  // defined, so MRPT puts all of it into yaw.
  if (std::abs(R_(2, 1)) + std::abs(R_(2, 2)) < 10 * std::numeric_limits<double>::epsilon()) {
    roll = 0.0;
    yaw = pitch > 0 ? std::atan2(R_(1, 2), R_(0, 2)) : std::atan2(-R_(1, 2), -R_(0, 2));
    return;
  }
  yaw = std::atan2(R_(1, 0), R_(0, 0));
  roll = std::atan2(R_(2, 1), R_(2, 2));
}

double Pose3D::yaw() const {
  double y, p, r;
  getYawPitchRoll(y, p, r);
  return y;
}

double Pose3D::pitch() const {
  double y, p, r;
  getYawPitchRoll(y, p, r);
  return p;
}

double Pose3D::roll() const {
  double y, p, r;
  getYawPitchRoll(y, p, r);
  return r;
}

Eigen::Quaterniond Pose3D::quaternion() const {
  Eigen::Quaterniond q(R_);
  // MRPT keeps the scalar part non-negative; doing the same makes round trips comparable.
  if (q.w() < 0) q.coeffs() *= -1.0;
  return q;
}

Eigen::Isometry3d Pose3D::asIsometry() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_;
  T.translation() = t_;
  return T;
}

TPose3D Pose3D::asTPose() const {
  TPose3D p{t_.x(), t_.y(), t_.z(), 0, 0, 0};
  getYawPitchRoll(p.yaw, p.pitch, p.roll);
  return p;
}

Pose3D Pose3D::compose(const Pose3D& other) const {
  Pose3D out;
  out.t_ = t_ + R_ * other.t_;
  out.R_ = R_ * other.R_;
  return out;
}

Pose3D Pose3D::inverse() const {
  Pose3D out;
  out.R_ = R_.transpose();
  out.t_ = -(out.R_ * t_);
  return out;
}

Pose3D Pose3D::inverseCompose(const Pose3D& reference) const {
  Pose3D out;
  out.R_ = reference.R_.transpose() * R_;
  out.t_ = reference.R_.transpose() * (t_ - reference.t_);
  return out;
}

bool Pose3D::isApprox(const Pose3D& other, double eps) const {
  return (t_ - other.t_).cwiseAbs().maxCoeff() <= eps &&
         (R_ - other.R_).cwiseAbs().maxCoeff() <= eps;
}

bool Pose3D::isIdentity() const {
  return t_.isZero(0.0) && R_ == Eigen::Matrix3d::Identity();
}

Pose3D opticalFrameInSensorFrame() {
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return Pose3D(Eigen::Vector3d::Zero(), R);
}

}  // namespace rangemap
