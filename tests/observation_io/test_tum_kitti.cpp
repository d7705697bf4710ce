#include <TestData.h>
#include <rangemap/files/FileError.h>
#include <rangemap/observation/io/KittiSequence.h>
#include <rangemap/observation/io/TumRgbdFolder.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <unordered_map>

using namespace rangemap;
using namespace rangemap::io;
using rangemap::test::TempDir;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

TEST(TumRgbdFolder, ShippedSampleWithPublishedFreiburg1Camera) {
  const TumRgbdFolder folder(test::projectData("tum_rgbd_fr1_rpy_10").string());
  ASSERT_EQ(folder.size(), 10u);
  EXPECT_DOUBLE_EQ(folder.camera().fx, 517.3);
  EXPECT_DOUBLE_EQ(folder.camera().cy, 255.3);
  const auto obs = folder.load(0);
  EXPECT_TRUE(obs->hasRangeImage);
  EXPECT_EQ(obs->rangeImage.cols(), 640);
  EXPECT_TRUE(obs->hasIntensityImage);  // rgb 1305031229.528748 is 36 µs away
  EXPECT_EQ(obs->intensityImage.type(), CV_8UC3);
  EXPECT_NEAR(timestampToUnixSeconds(obs->timestamp), 1305031229.528784, 1e-6);
  // A raw value of 5000 is one metre.
  const float max_depth = obs->rangeImage.maxCoeff();
  EXPECT_GT(max_depth, 1.0f);
  EXPECT_LT(max_depth, 10.0f);
  // The sensor pose turns the optical frame into the sensor frame.
  EXPECT_TRUE((Pose3D() + obs->sensorPose + opticalFrameInSensorFrame()).isApprox(Pose3D(), 1e-12));
}

TEST(TumRgbdFolder, CameraFromFolderNameOrOptionsOrAClearError) {
  EXPECT_DOUBLE_EQ(TumRgbdFolder::publishedCamera("rgbd_dataset_freiburg2_xyz")->fx, 520.9);
  EXPECT_DOUBLE_EQ(TumRgbdFolder::publishedCamera("tum_fr3_office")->fx, 535.4);
  EXPECT_FALSE(TumRgbdFolder::publishedCamera("my_kinect_run").has_value());
  TempDir dir;
  fs::create_directories(dir.path() / "my_run");
  fs::copy_file(test::projectData("tum_rgbd_fr1_rpy_10/depth.txt"), dir.path() / "my_run/depth.txt");
  try {
    TumRgbdFolder f((dir.path() / "my_run").string());
    FAIL();
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--intrinsics"));
  }
  TumRgbdOptions o;
  o.camera = TCamera();
  o.camera->fx = o.camera->fy = 500;
  o.camera->cx = 320, o.camera->cy = 240;
  const TumRgbdFolder f((dir.path() / "my_run").string(), o);
  EXPECT_EQ(f.camera().fx, 500);
  for (const double bad : {0.0, -5000.0, std::nan(""), HUGE_VAL}) {
    TumRgbdOptions scaled = o;
    scaled.depth_factor = bad;
    EXPECT_THROW(TumRgbdFolder((dir.path() / "my_run").string(), scaled), std::invalid_argument) << bad;
  }
  // The images are not there: loading names the missing file.
  try {
    f.load(0);
    FAIL();
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("depth/1305031229.528784.png"));
  }
}

TEST(TumRgbdFolder, SharedSixtyFramesEachWithAGroundTruthPose) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "tum_rgbd_fr1_rpy");
  const TumRgbdFolder folder(path.string());
  ASSERT_EQ(folder.size(), 60u);
  const auto gt = folder.groundTruth();
  ASSERT_TRUE(gt.has_value());
  for (std::size_t i = 0; i < folder.size(); ++i) {
    const double t = folder.timestamp(i);
    EXPECT_TRUE(gt->at(t, 0.02).has_value()) << "frame " << i;
    // A ground-truth sample within 20 ms.
    const auto near = std::min_element(gt->poses().begin(), gt->poses().end(),
                                       [&](const StampedPose& a, const StampedPose& b) { return std::abs(a.time - t) < std::abs(b.time - t); });
    EXPECT_LT(std::abs(near->time - t), 0.02);
  }
}

namespace {

/// Median nearest-neighbour distance from each of `a`'s points to `b` (searched in a 0.5 m grid).
double medianNearest(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  auto key = [](const Eigen::Vector3d& p) {
    const auto c = (p / 0.5).array().floor().cast<std::int64_t>();
    return (c.x() * 73856093) ^ (c.y() * 19349663) ^ (c.z() * 83492791);
  };
  std::unordered_multimap<std::int64_t, std::size_t> grid;
  for (std::size_t i = 0; i < b.size(); ++i) grid.emplace(key(b[i]), i);
  std::vector<double> d;
  for (const auto& p : a) {
    double best = 1e9;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto [lo, hi] = grid.equal_range(key(p + 0.5 * Eigen::Vector3d(dx, dy, dz)));
          for (auto it = lo; it != hi; ++it) best = std::min(best, (b[it->second] - p).norm());
        }
    d.push_back(best);
  }
  std::nth_element(d.begin(), d.begin() + long(d.size() / 2), d.end());
  return d[d.size() / 2];
}

std::vector<Eigen::Vector3d> worldPoints(const Observation3DRangeScan& obs, const Pose3D& pose) {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < obs.points3D_x.size(); i += 3) {
    const Eigen::Vector3d p(obs.points3D_x[i], obs.points3D_y[i], obs.points3D_z[i]);
    if (p.norm() < 3 || p.norm() > 40 || p.z() < -1.4) continue;  // as SOURCE.md's check: no ground
    out.push_back(pose.composePoint(p));
  }
  return out;
}

}  // namespace

// Consecutive KITTI scans put in the world with Tr⁻¹·P·Tr overlap: median nearest-neighbour
// residual under 5 cm (SOURCE.md measured 2.9 and 4.0 cm), against 15+ cm without the poses.
TEST(KittiSequence, SharedExcerptScansAlignThroughTheirPoses) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "kitti_odometry_00_excerpt/sequences/00");
  const KittiSequence seq(path.string());
  ASSERT_EQ(seq.size(), 4u);
  EXPECT_EQ(seq.frameIndex(0), 94u);
  EXPECT_NEAR(seq.timestamp(0), 9.74, 0.1);
  const Trajectory poses = seq.lidarPoses(seq.defaultPosesFile());
  EXPECT_EQ(poses.size(), 4541u);
  const auto s94 = seq.load(0), s95 = seq.load(1);
  EXPECT_EQ(s94->points3D_x.size(), 121618u);
  EXPECT_EQ(s94->points3D_intensity.size(), 121618u);
  const Pose3D p94 = *poses.at(seq.timestamp(0), 0.2), p95 = *poses.at(seq.timestamp(1), 0.2);
  const double aligned = medianNearest(worldPoints(*s95, p95), worldPoints(*s94, p94));
  const double unaligned = medianNearest(worldPoints(*s95, p94), worldPoints(*s94, p94));
  EXPECT_LT(aligned, 0.05);
  EXPECT_GT(unaligned, 2 * aligned);
}

TEST(KittiSequence, BadScanSizeIsAClearError) {
  TempDir dir;
  fs::create_directories(dir.path() / "velodyne");
  std::ofstream(dir.str("times.txt")) << "0.0\n0.1\n";
  std::ofstream(dir.str("calib.txt")) << "Tr: 1 0 0 0 0 1 0 0 0 0 1 0\n";
  std::ofstream(dir.str("velodyne/000001.bin")) << "0123456789";  // 10 bytes
  const KittiSequence seq(dir.str());
  try {
    seq.load(0);
    FAIL();
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("000001.bin"));
    EXPECT_THAT(e.what(), HasSubstr("multiple of 16"));
  }
}
