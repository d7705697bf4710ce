#include <ObservationFixtures.h>

#include <rangemap/observation/ObservationMemoryPool.h>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <numbers>

using namespace rangemap;

TEST(Observation, DefaultsFollowMrpt) {
  Observation3DRangeScan obs;
  EXPECT_FALSE(obs.hasPoints3D);
  EXPECT_FALSE(obs.hasRangeImage);
  EXPECT_TRUE(obs.range_is_depth);
  EXPECT_FLOAT_EQ(obs.maxRange, 5.0f);
  EXPECT_FLOAT_EQ(obs.stdError, 0.01f);
  EXPECT_FLOAT_EQ(obs.rangeUnits, 0.001f);
  EXPECT_TRUE(obs.sensorPose.isIdentity());
  EXPECT_TRUE(obs.doDepthAndIntensityCamerasCoincide());
  EXPECT_EQ(obs.cameraParams.fx, 0.0);  // MRPT 2.x: "not set"
  EXPECT_FALSE(obs.points3D_isExternallyStored());
  EXPECT_FALSE(obs.rangeImage_isExternallyStored());
}

TEST(Observation, SensorPoseAccessorsWithBothPoseTypes) {
  Observation3DRangeScan obs;
  obs.setSensorPose(TPose3D{1, 2, 3, 0.1, 0.2, 0.3});
  Pose3D p;
  obs.getSensorPose(p);
  EXPECT_NEAR(p.pitch(), 0.2, 1e-12);
  obs.setSensorPose(Pose3D(4, 5, 6, -0.5, 0, 0));
  TPose3D t;
  obs.getSensorPose(t);
  EXPECT_DOUBLE_EQ(t.x, 4);
  EXPECT_NEAR(t.yaw, -0.5, 1e-12);
}

TEST(Observation, SwapExchangesEverything) {
  auto a = rangemap::test::makeObservation(rangemap::test::makeCamera(4, 3, 5, 5, 2, 1), true,
                                           [](int, int) { return 1.0f; });
  a.project3DPointsFromDepthImage();
  a.sensorLabel = "A";
  a.points3D_setExternalStorage("a.bin");
  Observation3DRangeScan b;
  b.sensorLabel = "B";
  b.stdError = 0.5f;
  const float* data = a.points3D_x.data();
  a.swap(b);
  EXPECT_EQ(a.sensorLabel, "B");
  EXPECT_EQ(a.stdError, 0.5f);
  EXPECT_FALSE(a.hasRangeImage);
  EXPECT_EQ(b.sensorLabel, "A");
  EXPECT_EQ(b.points3D_x.data(), data);  // moved, not copied
  EXPECT_TRUE(b.points3D_isExternallyStored());
  EXPECT_EQ(b.points3D_getExternalStorageFile(), "a.bin");
  EXPECT_FALSE(a.points3D_isExternallyStored());
}

TEST(Observation, CloneIsDeep) {
  Observation3DRangeScan obs;
  obs.hasIntensityImage = true;
  obs.intensityImage = cv::Mat(2, 2, CV_8UC1, cv::Scalar(5));
  obs.points3D_x = {1, 2};
  const auto copy = obs.clone();
  copy->intensityImage.at<std::uint8_t>(0, 0) = 99;
  copy->points3D_x[0] = 42;
  EXPECT_EQ(obs.intensityImage.at<std::uint8_t>(0, 0), 5);
  EXPECT_EQ(obs.points3D_x[0], 1);
  const auto shared = obs.duplicateGetSmartPtr();
  EXPECT_EQ(shared->points3D_x, obs.points3D_x);
}

TEST(Observation, ResizePointsKeepsAllArraysInStep) {
  Observation3DRangeScan obs;
  obs.resizePoints3DVectors(10);
  EXPECT_EQ(obs.points3D_y.size(), 10u);
  EXPECT_EQ(obs.points3D_idxs_y.size(), 10u);
  EXPECT_TRUE(obs.points3D_rgb.empty());
  obs.points3D_rgb.resize(10);
  obs.resizePoints3DVectors(4);
  EXPECT_EQ(obs.points3D_rgb.size(), 4u);
}

TEST(Observation, MemoryPoolReusesBuffersOfDestroyedObservations) {
  // Emptied first: buffers left by earlier tests in the same process would be taken instead.
  detail::ObservationMemoryPool::setEnabled(false);
  detail::ObservationMemoryPool::setEnabled(true);
  const float* points = nullptr;
  const float* range = nullptr;
  {
    Observation3DRangeScan a;
    a.resizePoints3DVectors(300000);
    a.rangeImage_setSize(480, 640);
    points = a.points3D_x.data();
    range = a.rangeImage.data();
  }
  Observation3DRangeScan b;
  b.resizePoints3DVectors(250000);  // fits in the pooled buffer
  b.rangeImage_setSize(640, 480);   // same element count
  EXPECT_EQ(b.points3D_x.data(), points);
  EXPECT_EQ(b.rangeImage.data(), range);
  EXPECT_EQ(b.rangeImage.rows(), 640);
  detail::ObservationMemoryPool::setEnabled(false);
  {
    Observation3DRangeScan c;
    c.resizePoints3DVectors(300000);
  }
  EXPECT_FALSE(detail::ObservationMemoryPool::instance().takePoints(1).has_value());
  detail::ObservationMemoryPool::setEnabled(true);
}

TEST(Observation, TimestampsUseMrptsEpoch) {
  // 2016-05-10 11:24:03.617 UTC, the timestamp of MRPT's tests_rgbd.rawlog.
  const double unix_s = 1462879443.617;
  const TTimeStamp t = timestampFromUnixSeconds(unix_s);
  EXPECT_EQ(t, static_cast<TTimeStamp>((unix_s + 11644473600.0) * 1e7 + 0.5));
  EXPECT_NEAR(timestampToUnixSeconds(t), unix_s, 1e-6);
  EXPECT_EQ(timestampFromUnixSeconds(-11644473600.0), 0u);
}
