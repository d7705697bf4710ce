#include <TestData.h>
#include <rangemap/observation/FileError.h>
#include <rangemap/observation/io/RawlogReader.h>
#include <rangemap/observation/io/RawlogWriter.h>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <fstream>

using namespace rangemap;
using namespace rangemap::io;
using rangemap::test::TempDir;

namespace {

Observation3DRangeScan sample() {
  Observation3DRangeScan obs;
  obs.cameraParams.fx = 520.1, obs.cameraParams.fy = 519.2, obs.cameraParams.cx = 31.5, obs.cameraParams.cy = 23.25;
  obs.cameraParams.ncols = 64, obs.cameraParams.nrows = 48;
  obs.cameraParams.dist = {0.01, -0.02, 0.001, 0.002, 0.003, 0, 0, 0};
  obs.cameraParamsIntensity = obs.cameraParams;
  obs.cameraParamsIntensity.fx = 600;
  obs.relativePoseIntensityWRTDepth = Pose3D(0.025, 0, 0.001) + opticalFrameInSensorFrame();
  obs.hasRangeImage = true;
  obs.rangeImage_setSize(48, 64);
  for (int r = 0; r < 48; ++r)
    for (int c = 0; c < 64; ++c) obs.rangeImage(r, c) = (r + c) % 7 ? 0.5f + 0.001f * float(r * 64 + c) : 0.0f;
  obs.project3DPointsFromDepthImage();
  obs.hasIntensityImage = true;
  obs.intensityImage = cv::Mat(48, 64, CV_8UC3);
  cv::randu(obs.intensityImage, 0, 255);
  obs.hasConfidenceImage = true;
  obs.confidenceImage = cv::Mat(48, 64, CV_8UC1);
  cv::randu(obs.confidenceImage, 0, 255);
  obs.sensorPose = Pose3D(0.1, -0.2, 1.3, 0.4, -0.1, 0.05);
  obs.maxRange = 6.5f;
  obs.stdError = 0.015f;
  obs.timestamp = timestampFromUnixSeconds(1700000000.25);
  obs.sensorLabel = "KINECT";
  obs.range_is_depth = true;
  return obs;
}

}  // namespace

TEST(RawlogWriter, RoundTripThroughTheReader) {
  TempDir dir;
  const Observation3DRangeScan a = sample();
  Observation3DRangeScan b = sample();
  b.range_is_depth = false;
  b.hasIntensityImage = false;
  b.intensityImage.release();
  {
    RawlogWriter w(dir.str("out.rawlog"), "written by a test");
    w.write(a);
    w.write(b);
    w.close();
  }
  RawlogReader reader(dir.str("out.rawlog"));
  const auto ra = reader.next(), rb = reader.next();
  ASSERT_TRUE(ra && rb);
  EXPECT_FALSE(reader.next());
  EXPECT_FALSE(reader.stopped().has_value());
  EXPECT_EQ(reader.comment(), "written by a test");
  EXPECT_EQ(ra->points3D_x, a.points3D_x);
  EXPECT_EQ(ra->points3D_z, a.points3D_z);
  EXPECT_EQ(ra->points3D_idxs_x, a.points3D_idxs_x);
  EXPECT_LE((ra->rangeImage - a.rangeImage).cwiseAbs().maxCoeff(), 1e-6f);  // whole millimetres
  EXPECT_EQ(cv::norm(ra->intensityImage, a.intensityImage, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(ra->confidenceImage, a.confidenceImage, cv::NORM_INF), 0);
  EXPECT_TRUE(ra->sensorPose.isApprox(a.sensorPose, 1e-12));
  EXPECT_TRUE(ra->relativePoseIntensityWRTDepth.isApprox(a.relativePoseIntensityWRTDepth, 1e-12));
  EXPECT_EQ(ra->cameraParams.fx, a.cameraParams.fx);
  EXPECT_EQ(ra->cameraParams.dist, a.cameraParams.dist);
  EXPECT_EQ(ra->cameraParamsIntensity.fx, 600);
  EXPECT_EQ(ra->maxRange, a.maxRange);
  EXPECT_EQ(ra->stdError, a.stdError);
  EXPECT_EQ(ra->timestamp, a.timestamp);
  EXPECT_EQ(ra->sensorLabel, "KINECT");
  EXPECT_TRUE(ra->range_is_depth);
  EXPECT_FALSE(rb->range_is_depth);
  EXPECT_FALSE(rb->hasIntensityImage);
}

// A real MRPT 2.x file read, written and read again gives the same observation.
TEST(RawlogWriter, RealMrptFileSurvivesARoundTrip) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/tests_rgbd.rawlog");
  TempDir dir;
  RawlogReader in(path.string());
  const auto original = in.next();
  ASSERT_TRUE(original);
  {
    RawlogWriter w(dir.str("copy.rawlog"));
    w.write(*original);
    w.close();
  }
  RawlogReader again(dir.str("copy.rawlog"));
  const auto copy = again.next();
  ASSERT_TRUE(copy);
  EXPECT_EQ(copy->points3D_x, original->points3D_x);
  EXPECT_EQ(copy->points3D_idxs_y, original->points3D_idxs_y);
  EXPECT_EQ(copy->rangeImage, original->rangeImage);
  EXPECT_EQ(cv::norm(copy->intensityImage, original->intensityImage, cv::NORM_INF), 0);
  EXPECT_EQ(copy->timestamp, original->timestamp);
  EXPECT_TRUE(copy->relativePoseIntensityWRTDepth.isApprox(original->relativePoseIntensityWRTDepth, 1e-15));
}

TEST(RawlogWriter, UnfinishedWritesLeaveTheOldFile) {
  TempDir dir;
  const std::string path = dir.str("keep.rawlog");
  std::ofstream(path) << "old";
  {
    RawlogWriter w(path);
    Observation3DRangeScan bad = sample();
    bad.rangeImage(0, 1) = 100.0f;  // 100 m does not fit in uint16 millimetres
    EXPECT_THROW(w.write(bad), FileError);
  }  // destroyed without close()
  std::ifstream in(path);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), {}), "old");
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
  EXPECT_THROW(RawlogWriter(dir.str("no/such/dir/x.rawlog")), FileError);
}
