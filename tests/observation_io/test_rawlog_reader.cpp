#include <TestData.h>
#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>
#include <rangemap/observation/io/RawlogReader.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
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

// Landmark observations and MRPT 2.x odometry actions (v7) are stepped over: the whole file
// reads to its last byte, every object ending on its end marker.
TEST(RawlogReader, BearingRangeAndOdometryActionsAreSkipped) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/kf-slam_demo.rawlog");
  RawlogReader reader(path.string());
  EXPECT_FALSE(reader.next());
  EXPECT_FALSE(reader.stopped().has_value()) << reader.stopped()->message;
  EXPECT_GT(reader.skipped().at("CObservationBearingRange"), 0u);
  EXPECT_EQ(reader.skipped().at("CObservationBearingRange"), reader.skipped().at("CActionRobotMovement2D"));
}

namespace {

void appendHeader(std::vector<std::uint8_t>& out, const std::string& name, std::uint8_t version) {
  out.push_back(std::uint8_t(0x80 | name.size()));
  out.insert(out.end(), name.begin(), name.end());
  out.push_back(version);
}

template <class T>
void appendValue(std::vector<std::uint8_t>& out, T v) {
  const auto* b = reinterpret_cast<const std::uint8_t*>(&v);
  out.insert(out.end(), b, b + sizeof(T));
}

std::uint32_t u32At(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

/// The pieces of MRPT's CObservationIMU v3 test object, to re-encode in other versions.
struct ImuV3 {
  std::vector<std::uint8_t> header, pose, flags, timestamp, values, label;
};

ImuV3 splitImuV3(const std::vector<std::uint8_t>& raw) {
  ImuV3 p;
  std::size_t at = 1 + (raw[0] & 0x7f);
  p.header.assign(raw.begin(), raw.begin() + long(at));
  ++at;  // version
  const std::size_t pose_length = 1 + (raw[at] & 0x7f) + 1 + 12 * 8 + 1;
  p.pose.assign(raw.begin() + long(at), raw.begin() + long(at + pose_length));
  at += pose_length;
  const std::uint32_t n_flags = u32At(raw, at);
  p.flags.assign(raw.begin() + long(at + 4), raw.begin() + long(at + 4 + n_flags));
  at += 4 + n_flags;
  p.timestamp.assign(raw.begin() + long(at), raw.begin() + long(at + 8));
  at += 8;
  const std::uint32_t n_values = u32At(raw, at);
  p.values.assign(raw.begin() + long(at + 4), raw.begin() + long(at + 4 + 8 * n_values));
  at += 4 + 8 * n_values;
  p.label.assign(raw.begin() + long(at), raw.begin() + long(at + 4 + u32At(raw, at)));
  return p;
}

/// The same IMU reading as MRPT writes it in v4 (std::array members, no length prefixes), with
/// the first `fields` fields, as an MRPT release with that many IMU fields would.
std::vector<std::uint8_t> imuV4(const ImuV3& p, std::size_t fields) {
  std::vector<std::uint8_t> out = p.header;
  out.push_back(4);
  out.insert(out.end(), p.pose.begin(), p.pose.end());
  out.insert(out.end(), p.flags.begin(), p.flags.begin() + long(fields));
  out.insert(out.end(), p.timestamp.begin(), p.timestamp.end());
  out.insert(out.end(), p.values.begin(), p.values.begin() + long(8 * fields));
  out.insert(out.end(), p.label.begin(), p.label.end());
  out.push_back(0x88);
  return out;
}

}  // namespace

// v4's arrays carry no length, and MRPT's IMU field count has changed between releases: each
// object is stepped over whatever its count, also through gzip, and a cut one is an error.
TEST(RawlogReader, ImuV4IsSkippedWhateverItsFieldCount) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/test-imu-obs-format3.rawlog");
  const auto parts = splitImuV3(rangemap::test::readGzipFile(path.string()));
  ASSERT_EQ(parts.flags.size(), 31u);
  std::vector<std::uint8_t> log;
  for (std::size_t fields : {31u, 25u, 21u, 31u}) {
    const auto obj = imuV4(parts, fields);
    log.insert(log.end(), obj.begin(), obj.end());
  }
  TempDir dir;
  for (const bool gz : {false, true}) {
    const std::string file = dir.str(gz ? "imu4.rawlog.gz" : "imu4.rawlog");
    const auto bytes = gz ? gzipCompress(log) : log;
    rangemap::test::writeFileBytes(file, bytes.data(), bytes.size());
    RawlogReader reader(file);
    EXPECT_FALSE(reader.next());
    EXPECT_FALSE(reader.stopped().has_value()) << reader.stopped()->message;
    EXPECT_EQ(reader.skipped().at("CObservationIMU"), 4u);
  }
  const std::string cut = dir.str("cut.rawlog");
  rangemap::test::writeFileBytes(cut, log.data(), log.size() - 5);
  RawlogReader reader(cut);
  EXPECT_THROW(
      {
        while (reader.next()) {
        }
      },
      FileError);
}

// Covariance-carrying landmark observations (v3) hold one framed 3x3 CMatrixF per landmark.
TEST(RawlogReader, BearingRangeWithCovariancesIsSkipped) {
  std::vector<std::uint8_t> log;
  appendHeader(log, "mrpt::obs::CObservationBearingRange", 3);
  for (float f : {0.f, 6.f, 3.14f, 3.14f}) appendValue(log, f);
  appendHeader(log, "mrpt::poses::CPose3D", 3);
  for (double v : {0., 0., 0., 1., 0., 0., 0., 1., 0., 0., 0., 1.}) appendValue(log, v);  // x y z R
  log.push_back(0x88);
  appendValue(log, std::uint64_t{133000000000000000});
  log.push_back(1);  // validCovariances
  appendValue(log, std::uint32_t{2});
  for (int k = 0; k < 2; ++k) {
    for (float f : {2.f, 0.1f, 0.f}) appendValue(log, f);
    appendValue(log, std::int32_t{k});
    appendHeader(log, "mrpt::math::CMatrixF", 0);
    appendValue(log, std::uint32_t{3});
    appendValue(log, std::uint32_t{3});
    for (int i = 0; i < 9; ++i) appendValue(log, i % 4 == 0 ? 0.01f : 0.f);
    log.push_back(0x88);
  }
  appendValue(log, std::uint32_t{2});
  log.push_back('B');
  log.push_back('R');
  log.push_back(0x88);
  TempDir dir;
  rangemap::test::writeFileBytes(dir.str("br.rawlog"), log.data(), log.size());
  RawlogReader reader(dir.str("br.rawlog"));
  EXPECT_FALSE(reader.next());
  EXPECT_FALSE(reader.stopped().has_value()) << reader.stopped()->message;
  EXPECT_EQ(reader.skipped().at("CObservationBearingRange"), 1u);
}

// A camera image observation (v4) assembled from MRPT's own objects in tests_rgbd.rawlog (its
// sensor pose, a TCamera v4 and the CImage v9), between two IMU readings: it is stepped over
// and the reading after it is found.
TEST(RawlogReader, ImageObservationsAreSkipped) {
  RANGEMAP_REQUIRE_SHARED_DATA(rgbd, "mrpt/tests_rgbd.rawlog");
  RANGEMAP_REQUIRE_SHARED_DATA(imu, "mrpt/test-imu-obs-format3.rawlog");
  const auto mrpt = rangemap::test::readGzipFile(rgbd.string());
  const auto imu_object = rangemap::test::readGzipFile(imu.string());
  auto span = [&](std::size_t at, std::size_t length) {
    return std::vector<std::uint8_t>(mrpt.begin() + long(at), mrpt.begin() + long(at + length));
  };
  std::vector<std::uint8_t> log = imu_object;
  appendHeader(log, "mrpt::obs::CObservationImage", 4);
  for (const auto& part : {span(40, 119), span(5907809, 133), span(4986178, 921630)}) log.insert(log.end(), part.begin(), part.end());
  appendValue(log, std::uint64_t{133000000000000000});
  appendValue(log, std::uint32_t{3});
  for (char c : std::string("CAM")) log.push_back(std::uint8_t(c));
  log.push_back(0x88);
  log.insert(log.end(), imu_object.begin(), imu_object.end());
  TempDir dir;
  rangemap::test::writeFileBytes(dir.str("img.rawlog"), log.data(), log.size());
  RawlogReader reader(dir.str("img.rawlog"));
  EXPECT_FALSE(reader.next());
  EXPECT_FALSE(reader.stopped().has_value()) << reader.stopped()->message;
  EXPECT_EQ(reader.skipped().at("CObservationImage"), 1u);
  EXPECT_EQ(reader.skipped().at("CObservationIMU"), 2u);
}

// A class without a known layout cannot be stepped over (MRPT objects have no length field):
// reading stops there, naming the file, the class and the byte, and stays stopped.
TEST(RawlogReader, AnUnknownClassStopsWithAClearMessage) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/test-imu-obs-format3.rawlog");
  auto log = rangemap::test::readGzipFile(path.string());
  const std::size_t unknown_at = log.size();
  appendHeader(log, "mrpt::obs::CObservationSomethingNew", 0);
  for (int i = 0; i < 64; ++i) log.push_back(std::uint8_t(i));
  TempDir dir;
  const std::string file = dir.str("new.rawlog");
  rangemap::test::writeFileBytes(file, log.data(), log.size());
  RawlogReader reader(file);
  EXPECT_FALSE(reader.next());
  ASSERT_TRUE(reader.stopped().has_value());
  EXPECT_EQ(reader.stopped()->class_name, "mrpt::obs::CObservationSomethingNew");
  EXPECT_EQ(reader.stopped()->offset, unknown_at);
  EXPECT_EQ(reader.stopped()->observations_read, 0u);
  EXPECT_EQ(reader.skipped().at("CObservationIMU"), 1u);
  EXPECT_THAT(reader.stopped()->message, HasSubstr(file));
  EXPECT_THAT(reader.stopped()->message, HasSubstr("byte " + std::to_string(unknown_at)));
  EXPECT_FALSE(reader.next());  // and stays stopped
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
    rangemap::test::writeFileBytes(file, raw.data(), n);
    const int before = errors;
    attempt();
    EXPECT_EQ(errors, before + 1) << "truncated at " << n << " was read without an error";
  }
  // Bit flips anywhere.
  std::uniform_int_distribution<std::size_t> pos(0, raw.size() - 1);
  for (int k = 0; k < 300; ++k) {
    auto copy = raw;
    copy[pos(rng)] ^= std::uint8_t(1u << (k % 8));
    rangemap::test::writeFileBytes(file, copy.data(), copy.size());
    attempt();
  }
  // The same through gzip, truncated: zlib's error or ours, both named.
  const auto gz = gzipCompress(raw);
  rangemap::test::writeFileBytes(file, gz.data(), gz.size() / 2);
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
