// The end points of OctoMap-exact insertion (ScanFields::exact_points) against the plain pipeline
// a careful OctoMap user writes, with no rangemap code in it: OpenCV reads the depth PNG, TUM's
// formula p = T_world_cam · ((u − cx)·d/fx, (v − cy)·d/fy, d) with d = raw / 5000.0 in double,
// each point rounded once to float. They must be the same floats, point for point: then OctoMap
// builds the same tree from either at any resolution.
#include <TestData.h>
#include <rangemap/integration/ScanBuilder.h>
#include <rangemap/observation/io/TumRgbdFolder.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>

using namespace rangemap;

namespace {

std::vector<Eigen::Vector3f> plainPipelinePoints(const std::filesystem::path& file, const TCamera& K, const Pose3D& T) {
  const cv::Mat raw = cv::imread(file.string(), cv::IMREAD_ANYDEPTH);
  EXPECT_EQ(raw.type(), CV_16UC1) << file;
  std::vector<Eigen::Vector3f> points;
  for (int v = 0; v < raw.rows; ++v) {
    for (int u = 0; u < raw.cols; ++u) {
      const double d = raw.at<std::uint16_t>(v, u) / 5000.0;
      if (d <= 0) continue;
      const Eigen::Vector3d p = T.composePoint({(u - K.cx) * d / K.fx, (v - K.cy) * d / K.fy, d});
      points.emplace_back(float(p.x()), float(p.y()), float(p.z()));
    }
  }
  return points;
}

/// Every frame of a TUM folder with a ground-truth pose: rangemap's exact points are the plain
/// pipeline's, bit for bit, and so is the origin.
void expectThePlainPipelinesPoints(const std::filesystem::path& path, std::size_t min_points) {
  const io::TumRgbdFolder folder(path.string());
  const io::Trajectory gt = *folder.groundTruth();
  ScanFields fields;
  fields.exact_points = true;
  std::size_t points = 0, differing = 0;
  Scan scan;
  for (std::size_t f = 0; f < folder.size(); ++f) {
    const auto T = gt.at(folder.timestamp(f), 0.1);
    if (!T) continue;
    const std::vector<Eigen::Vector3f> plain = plainPipelinePoints(path / folder.depthFile(f), folder.camera(), *T);
    buildScan(*folder.load(f), *T, Eigen::Vector3d::Zero(), fields, {}, scan);
    ASSERT_EQ(scan.points.size(), plain.size()) << "frame " << f;
    for (std::size_t i = 0; i < plain.size(); ++i) differing += scan.points[i] != plain[i];
    points += plain.size();
    EXPECT_EQ(scan.origin, T->translation().cast<float>()) << "frame " << f;
  }
  EXPECT_GT(points, min_points);
  EXPECT_EQ(differing, 0u) << "of " << points << " points";
}

}  // namespace

TEST(ExactPoints, AreThePlainPipelinesOnTheShippedFrames) {
  expectThePlainPipelinesPoints(test::projectData("tum_rgbd_fr1_rpy_10"), 2000000);
}

// 14 M points, depths up to ~4 m (beyond 3 m the float image is more than 1e-3 units off the count).
TEST(ExactPoints, AreThePlainPipelinesOnSixtyFrames) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "tum_rgbd_fr1_rpy");
  expectThePlainPipelinesPoints(path, 10000000);
}

// Every 16-bit depth value, 0.2 mm to 13 m, held as a TUM reader holds it (float raw · 1/5000,
// rangeUnits 1/5000), through a pitched and turned camera pose.
TEST(ExactPoints, AreThePlainPipelinesForEveryDepthValue) {
  TCamera K;
  K.ncols = 256, K.nrows = 256, K.fx = 517.3, K.fy = 516.5, K.cx = 318.6, K.cy = 255.3;
  const float scale = static_cast<float>(1.0 / 5000.0);
  Observation3DRangeScan obs;
  obs.cameraParams = K;
  obs.range_is_depth = true;
  obs.rangeUnits = scale;
  obs.sensorPose = opticalFrameInSensorFrame().inverse();
  obs.hasRangeImage = true;
  obs.rangeImage_setSize(256, 256);
  for (int r = 0; r < 256; ++r) {
    for (int c = 0; c < 256; ++c) obs.rangeImage(r, c) = static_cast<float>(r * 256 + c) * scale;
  }
  const Pose3D T(1.37, -2.21, 1.52, 0.7, -0.4, 2.1);  // an optical-frame camera pose, as TUM's
  ScanFields fields;
  fields.exact_points = true;
  Scan scan;
  buildScan(obs, T, Eigen::Vector3d::Zero(), fields, {}, scan);
  ASSERT_EQ(scan.points.size(), 65535u);
  std::size_t differing = 0;
  for (int raw = 1; raw < 65536; ++raw) {
    const int v = raw / 256, u = raw % 256;
    const double d = raw / 5000.0;
    const Eigen::Vector3d p = T.composePoint({(u - K.cx) * d / K.fx, (v - K.cy) * d / K.fy, d});
    differing += scan.points[std::size_t(raw - 1)] != p.cast<float>();
  }
  EXPECT_EQ(differing, 0u);
}
