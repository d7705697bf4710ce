#include <rangemap/core/Pose3D.h>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using rangemap::Pose3D;
using rangemap::TPose3D;

namespace {

constexpr double kPi = std::numbers::pi;

// MRPT's closed form of R = Rz(yaw)·Ry(pitch)·Rx(roll) (mrpt-reference §3.2), written out
// independently of the Eigen angle-axis product the class uses.
Eigen::Matrix3d mrptRotation(double y, double p, double r) {
  const double cy = std::cos(y), sy = std::sin(y), cp = std::cos(p), sp = std::sin(p),
               cr = std::cos(r), sr = std::sin(r);
  Eigen::Matrix3d R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

void expectMatrixNear(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b, double tol) {
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), tol) << "a=\n" << a << "\nb=\n" << b;
}

}  // namespace

TEST(Pose3D, YawPitchRollMatchesMrptClosedForm) {
  for (double y : {-2.5, -0.3, 0.0, 1.1, 3.0}) {
    for (double p : {-1.2, -0.2, 0.0, 0.7, 1.4}) {
      for (double r : {-3.0, -0.5, 0.0, 0.9, 2.2}) {
        const Pose3D pose(1, 2, 3, y, p, r);
        expectMatrixNear(pose.rotation(), mrptRotation(y, p, r), 1e-14);
        double yy, pp, rr;
        pose.getYawPitchRoll(yy, pp, rr);
        EXPECT_NEAR(yy, y, 1e-12);
        EXPECT_NEAR(pp, p, 1e-12);
        EXPECT_NEAR(rr, r, 1e-12);
      }
    }
  }
}

TEST(Pose3D, QuaternionRoundTripAndMrptFormula) {
  const Pose3D pose(0.5, -1, 2, 0.4, -0.3, 1.2);
  const Eigen::Quaterniond q = pose.quaternion();
  EXPECT_GE(q.w(), 0);
  // mrpt-reference §2.3 (CPose3D v2): R from (qr, qx, qy, qz).
  const double qr = q.w(), qx = q.x(), qy = q.y(), qz = q.z();
  Eigen::Matrix3d R;
  R << qr * qr + qx * qx - qy * qy - qz * qz, 2 * (qx * qy - qr * qz), 2 * (qz * qx + qr * qy),
      2 * (qx * qy + qr * qz), qr * qr - qx * qx + qy * qy - qz * qz, 2 * (qy * qz - qr * qx),
      2 * (qz * qx - qr * qy), 2 * (qy * qz + qr * qx), qr * qr - qx * qx - qy * qy + qz * qz;
  expectMatrixNear(R, pose.rotation(), 1e-12);
  const Pose3D back = Pose3D::FromQuaternion(pose.translation(), q);
  EXPECT_TRUE(back.isApprox(pose, 1e-12));
}

TEST(Pose3D, NonUnitQuaternionIsNormalisedAndZeroRejected) {
  const Pose3D a = Pose3D::FromQuaternion(0, 0, 0, 2.0, 0, 0, 0);
  EXPECT_TRUE(a.isApprox(Pose3D(), 1e-15));
  const Pose3D b = Pose3D::FromQuaternion(1, 2, 3, 0.5 * 3, -0.5 * 3, 0.5 * 3, -0.5 * 3);
  EXPECT_TRUE(b.isApprox(Pose3D(1, 2, 3) + rangemap::opticalFrameInSensorFrame(), 1e-12));
  EXPECT_THROW(Pose3D::FromQuaternion(0, 0, 0, 0, 0, 0, 0), std::invalid_argument);
  EXPECT_THROW(Pose3D::FromQuaternion(0, 0, 0, NAN, 0, 0, 1), std::invalid_argument);
}

TEST(Pose3D, IsometryAndTPoseRoundTrips) {
  const Pose3D pose(-3, 4, 0.25, 2.0, 0.5, -1.0);
  EXPECT_TRUE(Pose3D(pose.asIsometry()).isApprox(pose, 1e-15));
  const TPose3D t = pose.asTPose();
  EXPECT_DOUBLE_EQ(t.x, -3);
  EXPECT_NEAR(t.yaw, 2.0, 1e-12);
  EXPECT_NEAR(t.pitch, 0.5, 1e-12);
  EXPECT_NEAR(t.roll, -1.0, 1e-12);
  EXPECT_TRUE(Pose3D(t).isApprox(pose, 1e-12));
  double v[12] = {1, 2, 3};
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(v + 3) = pose.rotation();
  EXPECT_TRUE(Pose3D::FromTranslationAndRowMajorRotation(v).isApprox(Pose3D(1, 2, 3) + Pose3D(0, 0, 0, 2.0, 0.5, -1.0), 1e-12));
}

TEST(Pose3D, CompositionInverseAndPointTransforms) {
  const Pose3D A(1, 2, 3, 0.3, -0.2, 0.9);
  const Pose3D B(-0.5, 0.1, 2, -1.4, 0.6, 0.2);
  const Eigen::Vector3d p(0.7, -1.3, 2.9);
  // ⊕ is (tA + RA·tB, RA·RB).
  const Pose3D AB = A + B;
  EXPECT_LE((AB.translation() - (A.translation() + A.rotation() * B.translation())).norm(), 1e-14);
  expectMatrixNear(AB.rotation(), A.rotation() * B.rotation(), 1e-14);
  EXPECT_LE((AB.composePoint(p) - A.composePoint(B.composePoint(p))).norm(), 1e-13);
  // Inverse and inverse composition.
  EXPECT_TRUE((A + A.inverse()).isApprox(Pose3D(), 1e-14));
  EXPECT_TRUE((A.inverse() + A).isApprox(Pose3D(), 1e-14));
  EXPECT_TRUE((AB - A).isApprox(B, 1e-13));
  EXPECT_TRUE((A - B).isApprox(B.inverse() + A, 1e-13));
  EXPECT_LE((A.inverseComposePoint(A.composePoint(p)) - p).norm(), 1e-13);
  EXPECT_LE((A.inverse().composePoint(p) - A.inverseComposePoint(p)).norm(), 1e-13);
}

TEST(Pose3D, GimbalLockPutsAllOfTheZRotationIntoYaw) {
  // pitch = +90°: only yaw − roll is observable.
  const Pose3D up(0, 0, 0, 0.3, kPi / 2, 0.1);
  double y, p, r;
  up.getYawPitchRoll(y, p, r);
  EXPECT_NEAR(p, kPi / 2, 1e-7);
  EXPECT_EQ(r, 0.0);
  EXPECT_NEAR(y, 0.3 - 0.1, 1e-7);
  expectMatrixNear(Pose3D(0, 0, 0, y, p, r).rotation(), up.rotation(), 1e-7);
  // pitch = −90°: only yaw + roll is observable.
  const Pose3D down(0, 0, 0, 0.3, -kPi / 2, 0.1);
  down.getYawPitchRoll(y, p, r);
  EXPECT_NEAR(p, -kPi / 2, 1e-7);
  EXPECT_EQ(r, 0.0);
  EXPECT_NEAR(y, 0.3 + 0.1, 1e-7);
  expectMatrixNear(Pose3D(0, 0, 0, y, p, r).rotation(), down.rotation(), 1e-7);
  // An exactly locked matrix (entries 0 and ±1) takes the gimbal-lock branch.
  Eigen::Matrix3d R;
  R << 0, 0, 1, 0, 1, 0, -1, 0, 0;  // pitch +90°, yaw = roll = 0
  Pose3D(Eigen::Vector3d::Zero(), R).getYawPitchRoll(y, p, r);
  EXPECT_DOUBLE_EQ(p, kPi / 2);
  EXPECT_DOUBLE_EQ(y, 0.0);
  EXPECT_DOUBLE_EQ(r, 0.0);
}

TEST(Pose3D, OpticalFrameRotation) {
  const Pose3D optical = rangemap::opticalFrameInSensorFrame();
  EXPECT_TRUE(optical.isApprox(Pose3D::FromDegrees(0, 0, 0, -90, 0, -90), 1e-15));
  const Eigen::Quaterniond q = optical.quaternion();
  EXPECT_NEAR(q.w(), 0.5, 1e-15);
  EXPECT_NEAR(q.x(), -0.5, 1e-15);
  EXPECT_NEAR(q.y(), 0.5, 1e-15);
  EXPECT_NEAR(q.z(), -0.5, 1e-15);
  // An optical point (u right, v down, w forward) is the sensor point (w, −u, −v).
  EXPECT_LE((optical.composePoint({1, 2, 3}) - Eigen::Vector3d(3, -1, -2)).norm(), 1e-15);
}

TEST(Pose3D, RejectsInvalidInput) {
  Eigen::Matrix3d scaled = 2 * Eigen::Matrix3d::Identity();
  EXPECT_THROW(Pose3D(Eigen::Vector3d::Zero(), scaled), std::invalid_argument);
  Eigen::Matrix3d reflection = Eigen::Matrix3d::Identity();
  reflection(2, 2) = -1;
  EXPECT_THROW(Pose3D(Eigen::Vector3d::Zero(), reflection), std::invalid_argument);
  EXPECT_THROW(Pose3D(NAN, 0, 0), std::invalid_argument);
  EXPECT_THROW(Pose3D(0, 0, 0, INFINITY, 0, 0), std::invalid_argument);
}
