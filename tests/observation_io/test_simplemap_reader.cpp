// The simplemap, Velodyne and rotating-scan readers on MRPT's samples (the localization simplemap in the pre-0.5.5
// framing with 2D pose PDFs, the VLP-16 scan):
// the values of their verified walks (mrpt-reference-2 §9.6, §11.9), and damaged copies.
#include <TestData.h>
#include <rangemap/files/FileError.h>
#include <rangemap/observation/io/RawlogReader.h>
#include <rangemap/observation/io/SimplemapReader.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

using namespace rangemap;
using rangemap::test::TempDir;

namespace {

using Scan2D = std::shared_ptr<Observation2DRangeScan>;

double degrees(double rad) { return rad * 180.0 / M_PI; }

}  // namespace

TEST(SimplemapReader, LocalizationDemoWalk) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/localization_demo.simplemap.gz");
  EXPECT_TRUE(io::isSimplemapFile(path.string()));
  io::SimplemapReader reader(path.string());
  ASSERT_EQ(reader.size(), 72u);
  const auto first = reader.next();
  ASSERT_TRUE(first);
  EXPECT_NEAR(first->robotPose.x(), 0.0, 1e-9);
  EXPECT_NEAR(degrees(first->robotPose.yaw()), -57.0, 0.01);
  ASSERT_EQ(first->observations.size(), 1u);
  const Scan2D scan = std::get<Scan2D>(first->observations[0]);
  ASSERT_EQ(scan->getScanSize(), 361u);
  EXPECT_FLOAT_EQ(scan->aperture, float(M_PI));
  EXPECT_TRUE(scan->rightToLeft);
  EXPECT_FLOAT_EQ(scan->maxRange, 80.0f);
  EXPECT_NEAR(scan->sensorPose.x(), 0.78, 1e-6);
  EXPECT_NEAR(scan->sensorPose.z(), 0.30, 1e-6);
  EXPECT_FLOAT_EQ(scan->scan[0], 1.87f);
  std::size_t valid = 0;
  for (std::size_t i = 0; i < 361; ++i) valid += scan->isValidRay(i);
  EXPECT_EQ(valid, 360u);
  EXPECT_FLOAT_EQ(scan->stdError, 0.01f);
  EXPECT_EQ(scan->timestamp, 127821583219487584u);
  EXPECT_NEAR(scan->beamAperture, 0.004363, 1e-6);
  EXPECT_NEAR(scan->getScanAngle(0), -double(float(M_PI)) / 2, 1e-12);  // the aperture is a float
  EXPECT_NEAR(scan->getScanAngle(360), double(float(M_PI)) / 2, 1e-12);
  std::optional<io::SimplemapKeyframe> last;
  while (auto kf = reader.next()) last = std::move(kf);
  EXPECT_EQ(reader.keyframesRead(), 72u);
  ASSERT_TRUE(last);
  EXPECT_NEAR(last->robotPose.x(), -4.2111, 1e-4);
  EXPECT_NEAR(last->robotPose.y(), -11.2226, 1e-4);
  EXPECT_NEAR(degrees(last->robotPose.yaw()), -1.53, 0.01);
  EXPECT_FALSE(reader.stopped());
}

// The 2D scan's point arithmetic: invalid rays become (0,0,0), valid ones r·(cos θ, sin θ, 0).
TEST(SimplemapReader, ScanPointsFollowTheRayAngles) {
  Observation2DRangeScan scan;
  scan.aperture = float(M_PI / 2);
  scan.rightToLeft = false;
  scan.resizeScan(3);
  scan.scan = {1.0f, 2.0f, 3.0f};
  scan.validRange = {1, 0, 1};
  const Observation3DRangeScan s3 = scan.toRangeScan3D();
  ASSERT_EQ(s3.points3D_x.size(), 3u);
  EXPECT_NEAR(s3.points3D_x[0], std::cos(M_PI / 4), 1e-6);
  EXPECT_NEAR(s3.points3D_y[0], std::sin(M_PI / 4), 1e-6);
  EXPECT_EQ(s3.points3D_x[1], 0.0f);
  EXPECT_EQ(s3.points3D_y[1], 0.0f);
  EXPECT_NEAR(s3.points3D_x[2], 3 * std::cos(M_PI / 4), 1e-6);
  EXPECT_NEAR(s3.points3D_y[2], -3 * std::sin(M_PI / 4), 1e-6);
}

// A NaN in a keyframe's pose, a cut file and trailing bytes are FileErrors naming the place.
TEST(SimplemapReader, DamagedSimplemapsAreFileErrors) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/localization_demo.simplemap.gz");
  const std::vector<std::uint8_t> bytes = rangemap::test::readGzipFile(path.string());
  ASSERT_EQ(bytes.size(), 153538u);
  TempDir dir;
  auto readAll = [](const std::string& file) {
    io::SimplemapReader reader(file);
    while (reader.next()) {
    }
  };
  rangemap::test::writeFileBytes(dir.str("plain.simplemap"), bytes);
  EXPECT_NO_THROW(readAll(dir.str("plain.simplemap")));

  std::vector<std::uint8_t> nan = bytes;
  const float quiet_nan = std::nanf("");
  std::memcpy(nan.data() + 73, &quiet_nan, 4);  // keyframe 0's CPose2D x
  rangemap::test::writeFileBytes(dir.str("nan.simplemap"), nan);
  try {
    readAll(dir.str("nan.simplemap"));
    ADD_FAILURE() << "a NaN pose was accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("nan.simplemap"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("58"), std::string::npos) << e.what();  // the CPose2D's offset
  }
  const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + 100000);
  rangemap::test::writeFileBytes(dir.str("cut.simplemap"), cut);
  EXPECT_THROW(readAll(dir.str("cut.simplemap")), FileError);
  std::vector<std::uint8_t> trailing = bytes;
  trailing.push_back(0x80 | 5);
  rangemap::test::writeFileBytes(dir.str("trailing.simplemap"), trailing);
  EXPECT_THROW(readAll(dir.str("trailing.simplemap")), FileError);
  EXPECT_FALSE(io::isSimplemapFile(dir.str("cut-does-not-exist")));
}

// MRPT's VLP-16 sample (mrpt-reference-2 §11.9) and damaged copies of it.
TEST(VelodyneScanReader, SampleFieldsAndDamagedCopies) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/test_velodyne_VLP16.rawlog");
  {
    io::RawlogReader reader(path.string());
    const auto e = reader.nextEntry();
    ASSERT_TRUE(e);
    const auto scan = std::get<std::shared_ptr<ObservationVelodyneScan>>(e->observation);
    EXPECT_EQ(scan->timestamp, 131641106610852680u);
    EXPECT_EQ(scan->minRange, 1.0);
    EXPECT_EQ(scan->maxRange, 120.0);
    EXPECT_NEAR(scan->sensorPose.z(), 0.09, 1e-8);  // stored from a float
    EXPECT_EQ(scan->scan_packets[0].bytes[1205], 0x22);  // VLP-16
    EXPECT_NEAR(std::asin(scan->calibration[0].sinVertCorrection) * 180 / M_PI, -15.0, 1e-6);
    EXPECT_FALSE(reader.nextEntry());
    EXPECT_FALSE(reader.stopped());
  }
  const std::vector<std::uint8_t> bytes = rangemap::test::readGzipFile(path.string());
  ASSERT_EQ(bytes.size(), 91845u);
  TempDir dir;
  auto readAll = [](const std::string& file) {
    io::RawlogReader reader(file);
    while (reader.nextEntry()) {
    }
  };
  std::vector<std::uint8_t> lasers = bytes;
  lasers[90588] = 17;
  rangemap::test::writeFileBytes(dir.str("lasers.rawlog"), lasers);
  try {
    readAll(dir.str("lasers.rawlog"));
    ADD_FAILURE() << "17 lasers were accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("calibration for 17 lasers"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("90588"), std::string::npos) << e.what();
  }
  std::vector<std::uint8_t> packets = bytes;
  packets[137] = 0x7f;  // packet count 0x7f00004b
  rangemap::test::writeFileBytes(dir.str("packets.rawlog"), packets);
  EXPECT_THROW(readAll(dir.str("packets.rawlog")), FileError);
  const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + 50000);
  rangemap::test::writeFileBytes(dir.str("cut.rawlog"), cut);
  EXPECT_THROW(readAll(dir.str("cut.rawlog")), FileError);
}

// A rotating scan stored in an external text file (MRPT >= 2.11.4) whose header claims
// 65535 x 65535 pixels is refused before anything that size is allocated.
TEST(RotatingScanReader, ImplausibleExternalSizeIsAFileError) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/rot_scan_2d.rawlog");
  std::vector<std::uint8_t> bytes = rangemap::test::readGzipFile(path.string());
  ASSERT_EQ(bytes.size(), 1271u);
  bytes[38] = bytes[39] = bytes[40] = bytes[41] = 0xFF;  // rowCount, columnCount
  std::vector<std::uint8_t> external = {2, 6, 0, 0, 0, 'p', 'x', '.', 't', 'x', 't', 0x88};  // storage 2, "px.txt"
  bytes.resize(177);
  bytes.insert(bytes.end(), external.begin(), external.end());
  TempDir dir;
  rangemap::test::writeFileBytes(dir.str("big.rawlog"), bytes);
  std::filesystem::create_directories(dir.str("big_Images"));
  rangemap::test::writeFileBytes(dir.str("big_Images/px.txt"), std::string("0 0 0 1 0 0 0\n"));
  io::RawlogReader reader(dir.str("big.rawlog"));
  try {
    reader.nextEntry();
    ADD_FAILURE() << "a 65535 x 65535 scan was accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("implausibly many"), std::string::npos) << e.what();
  }
}
