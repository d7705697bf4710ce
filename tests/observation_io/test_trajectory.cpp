#include <TestData.h>
#include <rangemap/files/FileError.h>
#include <rangemap/observation/io/Trajectory.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

using namespace rangemap;
using namespace rangemap::io;
using rangemap::test::TempDir;
using ::testing::HasSubstr;

namespace {

std::string write(const TempDir& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir.str(name)) << text;
  return dir.str(name);
}

void expectErrorAtLine(const std::string& path, std::uint64_t line, const std::string& what) {
  try {
    Trajectory::load(path);
    FAIL() << "expected a FileError";
  } catch (const FileError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(what));
    EXPECT_THAT(e.what(), HasSubstr(path));
  }
}

}  // namespace

TEST(Trajectory, TumFileWithCommentsAndInterpolation) {
  TempDir dir;
  const double s = std::sqrt(0.5);
  const auto path = write(dir, "gt.txt",
                          "# ground truth\n# timestamp tx ty tz qx qy qz qw\n"
                          "10.0 0 0 0 0 0 0 1\n\n"
                          "11.0 2 4 -2 0 0 " + std::to_string(s) + " " + std::to_string(s) + "\n");
  const Trajectory t = Trajectory::load(path);
  EXPECT_EQ(t.format(), TrajectoryFormat::tum);
  ASSERT_EQ(t.size(), 2u);
  PoseLookup why;
  const auto mid = t.at(10.5, 2.0, &why);
  ASSERT_TRUE(mid.has_value());
  EXPECT_EQ(why, PoseLookup::ok);
  EXPECT_TRUE(mid->translation().isApprox(Eigen::Vector3d(1, 2, -1)));
  EXPECT_NEAR(mid->yaw(), std::numbers::pi / 4, 1e-6);  // half of the 90° turn about z
  EXPECT_TRUE(t.at(11.0, 2.0)->isApprox(Pose3D(2, 4, -2, std::numbers::pi / 2, 0, 0), 1e-6));
  EXPECT_FALSE(t.at(9.99, 2.0, &why));
  EXPECT_EQ(why, PoseLookup::before_start);
  EXPECT_FALSE(t.at(11.01, 2.0, &why));
  EXPECT_EQ(why, PoseLookup::after_end);
  EXPECT_FALSE(t.at(10.5, 0.5, &why));
  EXPECT_EQ(why, PoseLookup::gap_too_large);
  // NaN passes every comparison: refused rather than looked up before the first sample.
  EXPECT_THROW(t.at(std::nan(""), 2.0), std::invalid_argument);
  EXPECT_THROW(t.at(10.5, std::nan("")), std::invalid_argument);
  EXPECT_THROW(t.at(10.5, -1.0), std::invalid_argument);
}

TEST(Trajectory, QuaternionsAreCheckedAndNormalised) {
  TempDir dir;
  const Trajectory t = Trajectory::load(write(dir, "a.txt", "1 0 0 0 0 0 0 1.01\n2 0 0 0 0 0 0 1.0000001\n"));
  ASSERT_EQ(t.warnings().size(), 1u);
  EXPECT_THAT(t.warnings()[0], HasSubstr("a.txt:1"));
  EXPECT_TRUE(t.poses()[0].pose.isApprox(Pose3D(), 1e-12));
  expectErrorAtLine(write(dir, "zero.txt", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 0\n"), 2, "zero quaternion");
  expectErrorAtLine(write(dir, "nan.txt", "# c\n1 0 0 nan 0 0 0 1\n"), 2, "NaN");
  expectErrorAtLine(write(dir, "cols.txt", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n"), 2, "exactly 8 numbers");
  expectErrorAtLine(write(dir, "seven.txt", "1 0 0 0 0 0 1\n"), 1, "expected 8 numbers");
  expectErrorAtLine(write(dir, "order.txt", "2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n"), 2, "does not increase");
  expectErrorAtLine(write(dir, "text.txt", "1 0 0 zero 0 0 0 1\n"), 1, "not a number");
  // Found by fuzz_trajectory: a quaternion whose squared norm overflows.
  expectErrorAtLine(write(dir, "huge.txt", "1 0 0 0 0 0 1e200 1e200\n"), 1, "too large");
  expectErrorAtLine(write(dir, "hugek.txt", "1e200 0 0 0 0 1 0 0 0 0 1 0\n"), 1, "");
  EXPECT_THROW(Trajectory::load(write(dir, "empty.txt", "# nothing\n")), FileError);
  EXPECT_THROW(Trajectory::load(dir.str("missing.txt")), FileError);
}

TEST(Trajectory, KittiRowsWithAndWithoutIndexAndTimes) {
  TempDir dir;
  const auto plain = write(dir, "k.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1.5 0 1 0 0 0 0 1 -2\n");
  const Trajectory a = Trajectory::load(plain);
  EXPECT_EQ(a.format(), TrajectoryFormat::kitti);
  EXPECT_EQ(a.poses()[1].time, 1.0);
  EXPECT_TRUE(a.poses()[1].pose.translation().isApprox(Eigen::Vector3d(1.5, 0, -2)));
  const std::vector<double> times = {0.0, 0.1037};
  EXPECT_DOUBLE_EQ(Trajectory::load(plain, TrajectoryFormat::detect, &times).poses()[1].time, 0.1037);
  const Trajectory b = Trajectory::load(write(dir, "ki.txt", "5 1 0 0 0 0 1 0 0 0 0 1 0\n7 1 0 0 1 0 1 0 0 0 0 1 0\n"));
  EXPECT_EQ(b.poses()[0].time, 5.0);
  EXPECT_EQ(b.poses()[1].time, 7.0);
  expectErrorAtLine(write(dir, "bad.txt", "2 0 0 0 0 2 0 0 0 0 2 0\n"), 1, "not a rotation");
  expectErrorAtLine(write(dir, "index.txt", "-3 1 0 0 0 0 1 0 0 0 0 1 0\n"), 1, "frame index");
}

// The shipped TUM ground truth: every depth frame has a pose interpolated between samples less
// than 20 ms apart.
TEST(Trajectory, ShippedTumGroundTruthCoversTheFrames) {
  const Trajectory gt = Trajectory::load(test::projectData("tum_rgbd_fr1_rpy_10/groundtruth.txt").string());
  EXPECT_EQ(gt.size(), 230u);
  for (double t : {1305031229.528784, 1305031229.825630}) {
    PoseLookup why;
    EXPECT_TRUE(gt.at(t, 0.02, &why).has_value());
  }
}
