// MRPT 2.x's projection options against MRPT 2.5.8's own unprojectInto: decimation, organised
// output and per-pixel range masks (with mark_invalid_ranges), on a real TUM frame that MRPT
// reads from a rangemap rawlog.
#include <TestData.h>
#include <TumFrames.h>
#include <rangemap/observation/Observation2DRangeScan.h>
#include <rangemap/observation/io/RawlogWriter.h>

#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservation3DRangeScan.h>
#include <mrpt/serialization/CArchive.h>

#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

using namespace rangemap;
using rangemap::test::TempDir;

namespace {

using MrptScan = mrpt::obs::CObservation3DRangeScan;

/// The frame as rangemap holds it and as MRPT reads it back from a rawlog.
struct BothScans {
  Observation3DRangeScan ours;
  MrptScan::Ptr theirs;
};

BothScans tumFrameInBoth(const TempDir& dir, const Pose3D& sensor_pose = Pose3D()) {
  BothScans both{test::tumDepthObservation(0), nullptr};
  both.ours.sensorLabel = "KINECT";
  both.ours.sensorPose = sensor_pose;
  {
    io::RawlogWriter writer(dir.str("frame.rawlog"), "");
    writer.write(both.ours);
    writer.close();
  }
  mrpt::io::CFileGZInputStream in(dir.str("frame.rawlog"));
  auto ar = mrpt::serialization::archiveFrom(in);
  both.theirs = std::dynamic_pointer_cast<MrptScan>(ar.ReadObject());
  return both;
}

/// MRPT's unprojectInto with these parameters gives rangemap's points and pixel indices.
void expectSameProjection(BothScans& both, const mrpt::obs::T3DPointsProjectionParams& pp,
                          const mrpt::obs::TRangeImageFilterParams& fp, const ProjectionOptions& options) {
  mrpt::maps::CSimplePointsMap cloud;
  both.theirs->unprojectInto(cloud, pp, fp);
  both.ours.project3DPointsFromDepthImage(options);
  ASSERT_EQ(cloud.size(), both.ours.points3D_x.size());
  std::size_t differing = 0, indices = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    float x, y, z;
    cloud.getPoint(i, x, y, z);
    differing += std::abs(x - both.ours.points3D_x[i]) > 1e-5f || std::abs(y - both.ours.points3D_y[i]) > 1e-5f ||
                 std::abs(z - both.ours.points3D_z[i]) > 1e-5f;
    // An organised cloud's empty pixels: MRPT leaves their indices as they were; rangemap gives
    // the pixel's.
    const bool empty = x == 0.0f && y == 0.0f && z == 0.0f;
    indices += !empty && (both.theirs->points3D_idxs_x[i] != both.ours.points3D_idxs_x[i] ||
                          both.theirs->points3D_idxs_y[i] != both.ours.points3D_idxs_y[i]);
  }
  EXPECT_EQ(differing, 0u) << "of " << cloud.size() << " points";
  EXPECT_EQ(indices, 0u) << "pixel indices differ";
}

/// The rays of two virtual scans that differ in validity or by more than float rounding (the
/// points themselves agree with MRPT's to 1e-5 m), and how many of ours are valid.
std::size_t differingRays(const mrpt::obs::CObservation2DRangeScan& theirs, const Observation2DRangeScan& ours, std::size_t& valid) {
  std::size_t differing = 0;
  valid = 0;
  for (std::size_t i = 0; i < ours.getScanSize(); ++i) {
    valid += ours.validRange[i] != 0;
    differing += theirs.getScanRangeValidity(i) != (ours.validRange[i] != 0) ||
                 std::abs(theirs.getScanRange(i) - ours.scan[i]) > 1e-5f;
  }
  return differing;
}

}  // namespace

TEST(MrptProjection, DecimationAndOrganisedOutputMatchMrpt258) {
  TempDir dir;
  BothScans both = tumFrameInBoth(dir);
  ASSERT_TRUE(both.theirs);
  for (int decimation : {1, 2, 8}) {
    for (bool organised : {false, true}) {
      SCOPED_TRACE("decimation " + std::to_string(decimation) + (organised ? ", organised" : ""));
      mrpt::obs::T3DPointsProjectionParams pp;
      pp.decimation = std::uint8_t(decimation);
      pp.MAKE_ORGANIZED = organised;
      ProjectionOptions options;
      options.decimation = decimation;
      options.make_organized = organised;
      expectSameProjection(both, pp, {}, options);
    }
  }
}

// Masks: a minimum over the left half, a maximum over the top half, both where they overlap,
// kept between or outside; rejected pixels marked invalid in both range images.
TEST(MrptProjection, RangeMasksMatchMrpt258) {
  TempDir dir;
  BothScans both = tumFrameInBoth(dir);
  ASSERT_TRUE(both.theirs);
  const Eigen::Index rows = both.ours.rangeImage.rows(), cols = both.ours.rangeImage.cols();
  mrpt::math::CMatrixF min_m(rows, cols), max_m(rows, cols);
  RangeImage min_r = RangeImage::Zero(rows, cols), max_r = RangeImage::Zero(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index c = 0; c < cols; ++c) {
      min_m(r, c) = min_r(r, c) = c < cols / 2 ? 0.9f : 0.0f;
      max_m(r, c) = max_r(r, c) = r < rows / 2 ? 1.4f : 0.0f;
    }
  }
  for (bool between : {true, false}) {
    SCOPED_TRACE(between ? "between" : "outside");
    mrpt::obs::T3DPointsProjectionParams pp;
    pp.USE_SSE2 = false;  // MRPT's SSE2 path compares strictly; its scalar path is the reference
    mrpt::obs::TRangeImageFilterParams fp;
    fp.rangeMask_min = &min_m;
    fp.rangeMask_max = &max_m;
    fp.rangeCheckBetween = between;
    ProjectionOptions options;
    options.range_mask_min = &min_r;
    options.range_mask_max = &max_r;
    options.range_check_between = between;
    expectSameProjection(both, pp, fp, options);
  }
  mrpt::obs::T3DPointsProjectionParams pp;
  pp.USE_SSE2 = false;
  mrpt::obs::TRangeImageFilterParams fp;
  fp.rangeMask_min = &min_m;
  fp.mark_invalid_ranges = true;
  ProjectionOptions options;
  options.range_mask_min = &min_r;
  options.mark_invalid_ranges = true;
  expectSameProjection(both, pp, fp, options);
  std::size_t zeros_ours = 0, zeros_theirs = 0;
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index c = 0; c < cols; ++c) {
      zeros_ours += both.ours.rangeImage(r, c) == 0.0f;
      zeros_theirs += both.theirs->rangeImage(r, c) == 0;
    }
  }
  EXPECT_EQ(zeros_ours, zeros_theirs);
  EXPECT_GT(zeros_ours, std::size_t(rows * cols / 4));
}

TEST(MrptProjection, BadOptionsAreRefused) {
  Observation3DRangeScan obs = test::tumDepthObservation(0);
  ProjectionOptions options;
  options.decimation = 7;  // 640 x 480 is no multiple of 7
  EXPECT_THROW(obs.project3DPointsFromDepthImage(options), std::invalid_argument);
  const RangeImage small = RangeImage::Zero(10, 10);
  options.decimation = 1;
  options.range_mask_min = &small;
  EXPECT_THROW(obs.project3DPointsFromDepthImage(options), std::invalid_argument);
}

// A virtual 2D laser scan from the depth image (2D SLAM on RGB-D robots): MRPT's
// convertTo2DScan and rangemap's give the same rays, for several fields of view and ray counts.
TEST(MrptProjection, ConvertTo2DScanMatchesMrpt258) {
  TempDir dir;
  BothScans both = tumFrameInBoth(dir);
  ASSERT_TRUE(both.theirs);
  for (const auto& [sup_deg, inf_deg, ratio] : {std::tuple{5.0, 5.0, 1.2}, std::tuple{10.0, 2.0, 1.01}, std::tuple{1.0, 20.0, 2.0}}) {
    SCOPED_TRACE(std::to_string(sup_deg) + " / " + std::to_string(inf_deg) + " deg, x" + std::to_string(ratio));
    mrpt::obs::T3DPointsTo2DScanParams mp;
    mp.sensorLabel = "VIRTUAL";
    mp.angle_sup = sup_deg * M_PI / 180;
    mp.angle_inf = inf_deg * M_PI / 180;
    mp.oversampling_ratio = ratio;
    mrpt::obs::CObservation2DRangeScan theirs;
    both.theirs->convertTo2DScan(theirs, mp);
    Points3DTo2DScanOptions op;
    op.sensorLabel = "VIRTUAL";
    op.angle_sup = mp.angle_sup;
    op.angle_inf = mp.angle_inf;
    op.oversampling_ratio = ratio;
    const Observation2DRangeScan ours = convertTo2DScan(both.ours, op);
    ASSERT_EQ(theirs.getScanSize(), ours.getScanSize());
    EXPECT_FLOAT_EQ(theirs.aperture, ours.aperture);
    EXPECT_EQ(theirs.rightToLeft, ours.rightToLeft);
    EXPECT_EQ(theirs.sensorLabel, "KINECT");  // MRPT 2.5.8 keeps the observation's label
    EXPECT_EQ(ours.sensorLabel, "VIRTUAL");
    std::size_t valid = 0;
    EXPECT_EQ(differingRays(theirs, ours, valid), 0u) << "of " << ours.getScanSize() << " rays";
    EXPECT_GT(valid, ours.getScanSize() / 2);
  }
}

// The variant seen from the robot's origin (use_origin_sensor_pose): the image's points in the
// robot frame, within a band of heights, binned by bearing. The camera is mounted off the robot's
// origin, pitched down and turned, so the sensor pose matters.
TEST(MrptProjection, ConvertTo2DScanFromTheRobotOriginMatchesMrpt258) {
  TempDir dir;
  BothScans both = tumFrameInBoth(dir, Pose3D(0.2, -0.1, 0.6, 0.3, 0.1, -0.05));
  ASSERT_TRUE(both.theirs);
  for (const auto& [z_min, z_max, ratio] : {std::tuple{-1e300, 1e300, 1.2}, std::tuple{0.1, 0.5, 0.5}, std::tuple{-0.3, 0.8, 2.0}}) {
    SCOPED_TRACE("z in [" + std::to_string(z_min) + ", " + std::to_string(z_max) + "], x" + std::to_string(ratio));
    mrpt::obs::T3DPointsTo2DScanParams mp;
    mp.use_origin_sensor_pose = true;
    mp.z_min = z_min;
    mp.z_max = z_max;
    mp.oversampling_ratio = ratio;
    mrpt::obs::CObservation2DRangeScan theirs;
    both.theirs->convertTo2DScan(theirs, mp);
    Points3DTo2DScanOptions op;
    op.use_origin_sensor_pose = true;
    op.z_min = z_min;
    op.z_max = z_max;
    op.oversampling_ratio = ratio;
    const Observation2DRangeScan ours = convertTo2DScan(both.ours, op);
    ASSERT_EQ(theirs.getScanSize(), ours.getScanSize());
    EXPECT_FLOAT_EQ(theirs.aperture, ours.aperture);
    EXPECT_TRUE(ours.rightToLeft);
    EXPECT_EQ(theirs.rightToLeft, ours.rightToLeft);
    EXPECT_TRUE(ours.sensorPose.translation().isZero());
    std::size_t valid = 0;
    EXPECT_EQ(differingRays(theirs, ours, valid), 0u) << "of " << ours.getScanSize() << " rays";
    EXPECT_GT(valid, ours.getScanSize() / 4);
  }
  Points3DTo2DScanOptions below_one;
  below_one.use_origin_sensor_pose = true;
  below_one.oversampling_ratio = 0.5;
  EXPECT_NO_THROW(convertTo2DScan(both.ours, below_one));
  below_one.use_origin_sensor_pose = false;
  EXPECT_THROW(convertTo2DScan(both.ours, below_one), std::invalid_argument);
  Points3DTo2DScanOptions huge;
  huge.oversampling_ratio = 1e12;  // would allocate terabytes of rays
  EXPECT_THROW(convertTo2DScan(both.ours, huge), std::invalid_argument);
  Observation3DRangeScan no_camera = both.ours;
  no_camera.cameraParams.fx = 0;
  EXPECT_THROW(convertTo2DScan(no_camera, {}), std::invalid_argument);
}
