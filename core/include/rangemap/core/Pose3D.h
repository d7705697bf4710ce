#pragma once

#include <rangemap/core/TPose3D.h>

#include <Eigen/Geometry>

namespace rangemap {

/// A rigid 6D pose in double precision, with MRPT's CPose3D conventions:
/// - angles are yaw (about Z), pitch (about Y), roll (about X), R = Rz(yaw)·Ry(pitch)·Rx(roll);
/// - composition A ⊕ B = (tA + RA·tB, RA·RB), written `A + B` or `A.compose(B)`;
/// - inverse composition A ⊖ B = B⁻¹ ⊕ A, written `A - B`: A expressed in the frame of B;
/// - a pose maps local points to its parent frame: p_parent = R·p_local + t.
/// Stored as a rotation matrix and a translation; angles are derived on request.
/// A value type: every method is const and thread-safe except assignment.
class Pose3D {
 public:
  /// The identity pose.
  Pose3D();
  /// From a translation (metres) and yaw, pitch, roll (radians), in MRPT's argument order.
  Pose3D(double x, double y, double z, double yaw = 0, double pitch = 0, double roll = 0);
  /// From a translation and a rotation matrix. Throws std::invalid_argument unless R is a proper
  /// rotation within 1e-6 (orthonormal, det = +1) and every entry is finite.
  Pose3D(const Eigen::Vector3d& translation, const Eigen::Matrix3d& rotation);
  /// From an Eigen isometry (its linear part must be a rotation, as above).
  explicit Pose3D(const Eigen::Isometry3d& T);
  /// From a TPose3D value.
  explicit Pose3D(const TPose3D& p);

  /// From a translation and a quaternion. The quaternion is normalised; a zero-length or
  /// non-finite one throws std::invalid_argument.
  static Pose3D FromQuaternion(const Eigen::Vector3d& translation, const Eigen::Quaterniond& q);
  /// From a translation and a quaternion given as (qw, qx, qy, qz), MRPT's (qr, qx, qy, qz).
  static Pose3D FromQuaternion(double x, double y, double z, double qw, double qx, double qy,
                               double qz);
  /// From MRPT's CPose3D serialization v3 layout: x, y, z, then R row-major (12 values).
  static Pose3D FromTranslationAndRowMajorRotation(const double values[12]);
  /// From yaw, pitch, roll given in degrees (a convenience for literals in tests and configs).
  static Pose3D FromDegrees(double x, double y, double z, double yaw_deg, double pitch_deg,
                            double roll_deg);

  double x() const { return t_.x(); }
  double y() const { return t_.y(); }
  double z() const { return t_.z(); }
  const Eigen::Vector3d& translation() const { return t_; }
  const Eigen::Matrix3d& rotation() const { return R_; }

  /// Yaw, pitch, roll (radians) recovered from R as MRPT does, pitch in [−π/2, π/2]. At gimbal
  /// lock (pitch = ±90°) roll is set to 0 and the whole rotation about Z goes into yaw.
  void getYawPitchRoll(double& yaw, double& pitch, double& roll) const;
  double yaw() const;
  double pitch() const;
  double roll() const;

  Eigen::Quaterniond quaternion() const;
  Eigen::Isometry3d asIsometry() const;
  TPose3D asTPose() const;

  /// this ⊕ other.
  Pose3D compose(const Pose3D& other) const;
  /// The inverse pose (Rᵀ, −Rᵀt).
  Pose3D inverse() const;
  /// other⁻¹ ⊕ this: this pose seen from the frame of `reference`.
  Pose3D inverseCompose(const Pose3D& reference) const;

  /// R·p + t: a point in this pose's local frame expressed in the parent frame.
  Eigen::Vector3d composePoint(const Eigen::Vector3d& local) const { return R_ * local + t_; }
  /// Rᵀ(p − t): a point of the parent frame expressed in this pose's local frame.
  Eigen::Vector3d inverseComposePoint(const Eigen::Vector3d& global) const {
    return R_.transpose() * (global - t_);
  }

  Pose3D operator+(const Pose3D& other) const { return compose(other); }
  Pose3D operator-(const Pose3D& reference) const { return inverseCompose(reference); }

  /// True when translations and every rotation entry differ by at most `eps`.
  bool isApprox(const Pose3D& other, double eps) const;
  /// The exact identity test, as used to skip work for an identity pose.
  bool isIdentity() const;

 private:
  Eigen::Vector3d t_;
  Eigen::Matrix3d R_;
};

/// The rotation from a sensor frame (+X forward, +Y left, +Z up) to a camera's optical frame
/// (x right, y down, z forward): yaw −90°, pitch 0, roll −90°. An optical-frame point (u, v, w)
/// is the sensor-frame point (w, −u, −v).
Pose3D opticalFrameInSensorFrame();

}  // namespace rangemap
