#include <ObservationFixtures.h>

#include <rangemap/observation/DepthProjection.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace rangemap;

namespace {

/// An organised cloud of a wavy surface seen by `cam`, as a SwissRanger would report it: sensor
/// frame, with the origin `offset` metres in front of the optical centre.
Observation3DRangeScan syntheticScan(const TCamera& cam, double offset) {
  const int W = static_cast<int>(cam.ncols), H = static_cast<int>(cam.nrows);
  auto obs = rangemap::test::makeObservation(cam, true, [&](int r, int c) {
    return static_cast<float>(2.0 + 0.3 * std::sin(c * 0.05) + 0.2 * std::cos(r * 0.07));
  });
  obs.resizePoints3DVectors(static_cast<std::size_t>(W * H));
  for (int r = 0; r < H; ++r) {
    for (int c = 0; c < W; ++c) {
      const Eigen::Vector3f k = pixelDirection(cam, r, c, true);
      const double d = obs.rangeImage(r, c);
      const std::size_t i = static_cast<std::size_t>(r * W + c);
      obs.points3D_x[i] = static_cast<float>(d * k.x() - offset);
      obs.points3D_y[i] = static_cast<float>(d * k.y());
      obs.points3D_z[i] = static_cast<float>(d * k.z());
      obs.points3D_idxs_x[i] = static_cast<std::uint16_t>(c);
      obs.points3D_idxs_y[i] = static_cast<std::uint16_t>(r);
    }
  }
  obs.hasPoints3D = true;
  return obs;
}

}  // namespace

TEST(Calibration, RecoversPinholeIntrinsicsFromAnOrganisedCloud) {
  const TCamera truth = rangemap::test::makeCamera(176, 144, 221.5, 219.0, 89.3, 70.8);
  const auto obs = syntheticScan(truth, 0.01);
  TCamera out;
  const double err = Observation3DRangeScan::recoverCameraCalibrationParameters(obs, out, 0.01);
  EXPECT_LT(err, 0.05);
  EXPECT_NEAR(out.fx, truth.fx, 0.005 * truth.fx);
  EXPECT_NEAR(out.fy, truth.fy, 0.005 * truth.fy);
  EXPECT_NEAR(out.cx, truth.cx, 0.005 * truth.cx);
  EXPECT_NEAR(out.cy, truth.cy, 0.005 * truth.cy);
  EXPECT_EQ(out.ncols, 176u);
  EXPECT_EQ(out.nrows, 144u);
  EXPECT_DOUBLE_EQ(out.focalLengthMeters, 0.01);
}

TEST(Calibration, RecoversDistortionAndWorksOnCompactedClouds) {
  TCamera truth = rangemap::test::makeCamera(320, 240, 300.0, 305.0, 161.0, 118.0);
  truth.distortion = DistortionModel::plumb_bob;
  truth.dist = {-0.08, 0.02, 0.001, -0.0015, 0, 0, 0, 0};
  auto obs = syntheticScan(truth, 0.0);
  // Drop every third point to make the cloud compacted; pixel indices keep it usable.
  Observation3DRangeScan compact = obs;
  std::size_t m = 0;
  for (std::size_t i = 0; i < obs.points3D_x.size(); ++i) {
    if (i % 3 == 1) continue;
    compact.points3D_x[m] = obs.points3D_x[i];
    compact.points3D_y[m] = obs.points3D_y[i];
    compact.points3D_z[m] = obs.points3D_z[i];
    compact.points3D_idxs_x[m] = obs.points3D_idxs_x[i];
    compact.points3D_idxs_y[m] = obs.points3D_idxs_y[i];
    ++m;
  }
  compact.resizePoints3DVectors(m);
  TCamera out;
  const double err = Observation3DRangeScan::recoverCameraCalibrationParameters(compact, out, 0.0);
  EXPECT_LT(err, 0.05);
  EXPECT_NEAR(out.fx, truth.fx, 0.005 * truth.fx);
  EXPECT_NEAR(out.fy, truth.fy, 0.005 * truth.fy);
  EXPECT_NEAR(out.cx, truth.cx, 0.005 * truth.cx);
  EXPECT_NEAR(out.cy, truth.cy, 0.005 * truth.cy);
  EXPECT_NEAR(out.k1(), truth.k1(), 0.01);
  // Projecting with the recovered camera reproduces the cloud.
  Observation3DRangeScan check = obs;
  check.cameraParams = out;
  check.project3DPointsFromDepthImage();
  double worst = 0;
  for (std::size_t i = 0; i < obs.points3D_x.size(); ++i) {
    worst = std::max(worst, double(std::abs(check.points3D_y[i] - obs.points3D_y[i])));
  }
  EXPECT_LT(worst, 2e-3);
}

TEST(Calibration, RejectsUnusableInput) {
  Observation3DRangeScan obs;
  TCamera out;
  EXPECT_THROW(Observation3DRangeScan::recoverCameraCalibrationParameters(obs, out), std::invalid_argument);
  obs = rangemap::test::makeObservation(rangemap::test::makeCamera(30, 30, 25, 25, 15, 15), true,
                                        [](int, int) { return 1.0f; });
  obs.hasPoints3D = true;
  obs.points3D_x = {1, 2};
  obs.points3D_y = {0, 0};
  obs.points3D_z = {0, 0};
  EXPECT_THROW(Observation3DRangeScan::recoverCameraCalibrationParameters(obs, out), std::invalid_argument);
}
