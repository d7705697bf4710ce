#include <TestData.h>
#include <rangemap/observation/AtomicFile.h>
#include <rangemap/observation/FileError.h>
#include <rangemap/observation/io/RawlogReader.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <fstream>
#include <random>

using namespace rangemap;
using namespace rangemap::io;
using rangemap::test::TempDir;
using ::testing::HasSubstr;

namespace {

std::vector<std::shared_ptr<Observation3DRangeScan>> readAll(RawlogReader& r) {
  std::vector<std::shared_ptr<Observation3DRangeScan>> out;
  while (auto obs = r.next()) out.push_back(obs);
  return out;
}


void writeBytes(const std::string& path, const std::uint8_t* data, std::size_t n) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n));
}

}  // namespace

// MRPT 2.x, observation v9: the stored points are MRPT's own projection of the range image.
TEST(RawlogReader, TestsRgbdV9PointsEqualReprojection) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/tests_rgbd.rawlog");
  RawlogReader reader(path.string());
  const auto all = readAll(reader);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_FALSE(reader.stopped().has_value());
  const auto& obs = *all[0];
  EXPECT_EQ(obs.rangeImage.cols(), 640);
  EXPECT_EQ(obs.rangeImage.rows(), 480);
  ASSERT_EQ(obs.points3D_x.size(), 273225u);
  ASSERT_EQ(obs.points3D_idxs_x.size(), 273225u);
  EXPECT_TRUE(obs.range_is_depth);
  EXPECT_TRUE(obs.hasIntensityImage);
  EXPECT_EQ(obs.intensityImage.type(), CV_8UC3);
  EXPECT_EQ(obs.intensityImage.cols, 640);
  EXPECT_NEAR(timestampToUnixSeconds(obs.timestamp), 1462879443.617, 0.001);  // 2016-05-10 11:24:03.617 UTC
  Observation3DRangeScan re = obs;
  re.cameraParams.distortion = DistortionModel::none;  // MRPT's points were made without it
  re.project3DPointsFromDepthImage();
  ASSERT_EQ(re.points3D_x.size(), obs.points3D_x.size());
  double worst = 0;
  for (std::size_t i = 0; i < obs.points3D_x.size(); ++i) {
    ASSERT_EQ(re.points3D_idxs_x[i], obs.points3D_idxs_x[i]);
    ASSERT_EQ(re.points3D_idxs_y[i], obs.points3D_idxs_y[i]);
    worst = std::max({worst, double(std::abs(re.points3D_x[i] - obs.points3D_x[i])),
                      double(std::abs(re.points3D_y[i] - obs.points3D_y[i])), double(std::abs(re.points3D_z[i] - obs.points3D_z[i]))});
  }
  EXPECT_LT(worst, 2e-7);  // one float ulp at most: the projection does MRPT's float arithmetic
}

// The same scene written by MRPT 1.5 (v8, float range in metres, JPEG intensity, a depth
// camera that says 640x488).
TEST(RawlogReader, TestsRgbdMrpt1V8SameRangesAndFixedCamera) {
  RANGEMAP_REQUIRE_SHARED_DATA(v8, "mrpt/tests_rgbd_mrpt1.rawlog");
  RANGEMAP_REQUIRE_SHARED_DATA(v9, "mrpt/tests_rgbd.rawlog");
  RawlogReader a(v8.string()), b(v9.string());
  const auto old_obs = a.next(), new_obs = b.next();
  ASSERT_TRUE(old_obs && new_obs);
  EXPECT_EQ(old_obs->cameraParams.ncols, 640u);
  EXPECT_EQ(old_obs->cameraParams.nrows, 480u);  // fixed from 488 to the image's size, as MRPT does
  ASSERT_EQ(old_obs->rangeImage.rows(), new_obs->rangeImage.rows());
  EXPECT_LE((old_obs->rangeImage - new_obs->rangeImage).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_TRUE(old_obs->hasIntensityImage);
  EXPECT_EQ(old_obs->intensityImage.cols, 640);  // decoded from JPEG
  EXPECT_EQ(old_obs->points3D_x.size(), 273225u);
}

// MRPT's floor test (mrpt-reference §6): projecting the range image of a camera looking at the
// floor, with its sensor pose, puts the points in a thin band around z = 0.
TEST(RawlogReader, GroundObservationPassesMrptsFloorHistogram) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/test-3d-obs-ground.rawlog");
  RawlogReader reader(path.string());
  auto obs = reader.next();
  ASSERT_TRUE(obs);
  EXPECT_FALSE(obs->hasPoints3D);
  EXPECT_EQ(obs->rangeImage.cols(), 320);
  EXPECT_NEAR(obs->sensorPose.z(), 1.2731, 1e-3);
  obs->cameraParams.distortion = DistortionModel::none;
  obs->project3DPointsFromDepthImage();
  EXPECT_EQ(obs->points3D_x.size(), 37662u);
  std::vector<int> bins(30, 0);
  for (std::size_t i = 0; i < obs->points3D_x.size(); ++i) {
    const Eigen::Vector3d p = obs->sensorPose.composePoint({obs->points3D_x[i], obs->points3D_y[i], obs->points3D_z[i]});
    const int b = static_cast<int>(std::floor((p.z() + 0.15) / 0.01));
    if (b >= 0 && b < 30) ++bins[std::size_t(b)];
  }
  EXPECT_LE(bins[11], 100);
  EXPECT_LE(bins[12], 1000);
  EXPECT_GE(bins[14], 12000);
  EXPECT_LE(bins[18], 700);
  EXPECT_LE(bins[19], 20);
  EXPECT_FALSE(reader.next());
  EXPECT_FALSE(reader.stopped().has_value());
}

// 2D range scans and odometry actions have known layouts: they are stepped over and counted
// (and every one of them must end on its end-of-object marker, which checks the layouts).
TEST(RawlogReader, KnownClassesAreSkippedAndCounted) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/localization_demo.rawlog");
  RawlogReader reader(path.string());
  EXPECT_FALSE(reader.next());
  EXPECT_FALSE(reader.stopped().has_value());
  EXPECT_EQ(reader.skipped().at("CActionRobotMovement2D"), 37u);
  EXPECT_EQ(reader.skipped().at("CObservation2DRangeScan"), 37u);
}

TEST(RawlogReader, ImuObservationsAreSkippedAndCounted) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/test-imu-obs-format3.rawlog");
  RawlogReader reader(path.string());
  EXPECT_FALSE(reader.next());
  EXPECT_FALSE(reader.stopped().has_value());
  EXPECT_EQ(reader.skipped().at("CObservationIMU"), 1u);
}

TEST(RawlogReader, FilesWithOtherClassesStopWithAClearMessage) {
  for (const char* name : {"mrpt/kf-slam_demo.rawlog"}) {
    RANGEMAP_REQUIRE_SHARED_DATA(path, name);
    RawlogReader reader(path.string());
    EXPECT_FALSE(reader.next());
    ASSERT_TRUE(reader.stopped().has_value()) << name;
    EXPECT_EQ(reader.stopped()->observations_read, 0u);
    EXPECT_THAT(reader.stopped()->message, HasSubstr(path.string()));
    EXPECT_THAT(reader.stopped()->message, HasSubstr("byte"));
    EXPECT_FALSE(reader.next());  // and stays stopped
  }
  RANGEMAP_REQUIRE_SHARED_DATA(kf, "mrpt/kf-slam_demo.rawlog");
  RawlogReader r(kf.string());
  r.next();
  EXPECT_EQ(r.stopped()->class_name, "mrpt::obs::CObservationBearingRange");
  EXPECT_EQ(r.stopped()->offset, 30u);
}

// A rawlog truncated at any byte, or with any byte flipped, is a FileError (or a clean stop at
// an unknown class), never a crash, a hang or a huge allocation.
TEST(RawlogReader, TruncationAndBitFlipsGiveErrorsNotCrashes) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/test-3d-obs-ground.rawlog");
  TempDir dir;
  const auto raw = rangemap::test::readGzipFile(path.string());
  ASSERT_EQ(raw.size(), 320022u);
  std::mt19937 rng(1);
  const std::string file = dir.str("damaged.rawlog");
  int errors = 0;
  auto attempt = [&]() {
    try {
      RawlogReader reader(file);
      while (reader.next()) {
      }
    } catch (const FileError& e) {
      EXPECT_THAT(e.what(), HasSubstr(file));
      ++errors;
    }
  };
  // Truncations: at every byte of the headers, then spread through the payload.
  std::vector<std::size_t> cuts;
  for (std::size_t n = 1; n < 200; ++n) cuts.push_back(n);
  for (std::size_t n = 200; n < raw.size(); n += 997) cuts.push_back(n);
  for (std::size_t n : cuts) {
    writeBytes(file, raw.data(), n);
    const int before = errors;
    attempt();
    EXPECT_EQ(errors, before + 1) << "truncated at " << n << " was read without an error";
  }
  // Bit flips anywhere.
  std::uniform_int_distribution<std::size_t> pos(0, raw.size() - 1);
  for (int k = 0; k < 300; ++k) {
    auto copy = raw;
    copy[pos(rng)] ^= std::uint8_t(1u << (k % 8));
    writeBytes(file, copy.data(), copy.size());
    attempt();
  }
  // The same through gzip, truncated: zlib's error or ours, both named.
  const auto gz = gzipCompress(raw);
  writeBytes(file, gz.data(), gz.size() / 2);
  const int before = errors;
  attempt();
  EXPECT_EQ(errors, before + 1);
}

TEST(RawlogReader, ImagesDirectoryFollowsMrpt) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "run_images");
  EXPECT_EQ(detectImagesDirectory(dir.str("run.rawlog")), dir.str("run_images"));
  EXPECT_EQ(detectImagesDirectory(dir.str("other.rawlog")), dir.str("other_Images"));
}
