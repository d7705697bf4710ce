// The simplemap reader on MRPT's localization simplemap (pre-0.5.5 framing, 2D pose PDFs):
// the values of its verified walk (mrpt-reference-2 §9.6), and damaged copies of it.
#include <TestData.h>
#include <rangemap/files/FileError.h>
#include <rangemap/observation/io/SimplemapReader.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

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
