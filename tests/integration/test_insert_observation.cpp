#include <TumFrames.h>
#include <TestData.h>
#include <rangemap/integration/InsertObservation.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/VoxelMap.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <tuple>

using namespace rangemap;

namespace {

constexpr double kHalfPi = std::numbers::pi / 2;

OccupancyOctree octree(double res = 0.1, const Eigen::Vector3d& origin = Eigen::Vector3d::Zero()) {
  OccupancyOptions o;
  o.resolution = res;
  return OccupancyOctree({o}, origin);
}

Observation3DRangeScan pointObservation(std::vector<Eigen::Vector3f> pts) {
  Observation3DRangeScan obs;
  obs.hasPoints3D = true;
  for (const auto& p : pts) {
    obs.points3D_x.push_back(p.x());
    obs.points3D_y.push_back(p.y());
    obs.points3D_z.push_back(p.z());
  }
  return obs;
}

}  // namespace

// robotPose ⊕ sensorPose ⊕ p, worked by hand: p = (1.03, 0.02, 0.01); sensor at (0,0,1) turned
// 90° left; robot at (10,0,0) turned 90° left. sensor ⊕ p = (−0.02, 1.03, 1.01);
// robot ⊕ that = (10 − 1.03, −0.02, 1.01) = (8.97, −0.02, 1.01).
TEST(InsertObservation, PointsGoThroughRobotAndSensorPoses) {
  auto map = octree();
  auto obs = pointObservation({{1.03f, 0.02f, 0.01f}});
  obs.sensorPose = Pose3D(0, 0, 1, kHalfPi, 0, 0);
  const Pose3D robot(10, 0, 0, kHalfPi, 0, 0);
  ObservationInsertStats stats;
  EXPECT_TRUE(insertObservationInto(map, obs, &robot, {}, &stats));
  EXPECT_EQ(map.stateAt({8.97, -0.02, 1.01}), Occupancy::occupied);
  EXPECT_EQ(map.stateAt({9.5, -0.01, 1.005}), Occupancy::free);  // on the ray from (10, 0, 1)
  EXPECT_EQ(map.stateAt({10.05, 0.05, 1.05}), Occupancy::free);   // the sensor's own voxel
  EXPECT_EQ(stats.scan.points, 1u);
  EXPECT_EQ(stats.map.occupied_updates, 1u);
}

TEST(InsertObservation, MemberTemplateForwardsToTheIntegration) {
  auto map = octree();
  const auto obs = pointObservation({{2.05f, 0.05f, 0.05f}});
  const Pose3D robot(0, 0, 0);
  EXPECT_TRUE(obs.insertObservationInto(&map, &robot));
  EXPECT_TRUE(obs.insertObservationInto(&map));  // null robot pose: identity
  EXPECT_EQ(map.stateAt({2.05, 0.05, 0.05}), Occupancy::occupied);
}

TEST(InsertObservation, InvalidPointsAreCountedNeverInserted) {
  auto map = octree();
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const auto obs = pointObservation({{0, 0, 0}, {nan, 1, 1}, {1, inf, 1}, {1.05f, 0.05f, 0.05f}});
  ObservationInsertStats stats;
  insertObservationInto(map, obs, nullptr, {}, &stats);
  EXPECT_EQ(stats.scan.invalid, 3u);
  EXPECT_EQ(stats.scan.points, 1u);
  EXPECT_EQ(stats.map.occupied_updates, 1u);
}

TEST(InsertObservation, RangeImageOnlyIsProjectedOnTheFly) {
  auto map = octree();
  Observation3DRangeScan obs;
  obs.hasRangeImage = true;
  obs.cameraParams.fx = obs.cameraParams.fy = 10;
  obs.cameraParams.cx = obs.cameraParams.cy = 3.5;
  obs.rangeImage_setSize(8, 8);
  obs.rangeImage.setConstant(2.03f);
  obs.rangeImage(0, 0) = 0;
  ObservationInsertStats stats;
  EXPECT_TRUE(insertObservationInto(map, obs, nullptr, {}, &stats));
  EXPECT_TRUE(stats.scan.projected);
  EXPECT_EQ(stats.scan.points, 63u);
  EXPECT_FALSE(obs.hasPoints3D);  // the observation itself is untouched
  // Pixel (3, 3): y = z = (3.5 − 3)/10 · 2.03 = 0.1015.
  EXPECT_EQ(map.stateAt({2.03, 0.1015, 0.1015}), Occupancy::occupied);
  Observation3DRangeScan empty;
  EXPECT_THROW(insertObservationInto(map, empty), std::invalid_argument);
}

// A map whose frame sits at UTM-sized coordinates keeps centimetres: the world point is
// (500003.07, 4000002.03, 101.01); float world coordinates would be off by up to 0.25 m.
TEST(InsertObservation, MapOriginKeepsPrecisionAtUtmScale) {
  const Eigen::Vector3d origin(500000.0, 4000000.0, 100.0);
  auto map = octree(0.02, origin);
  const auto obs = pointObservation({{3.0f, 2.0f, 1.0f}});
  const Pose3D robot(500000.07, 4000000.03, 100.01, 0, 0, 0);
  insertObservationInto(map, obs, &robot);
  const Eigen::Vector3d expected = Eigen::Vector3d(500003.07, 4000002.03, 101.01) - origin;
  EXPECT_EQ(map.stateAt(expected), Occupancy::occupied);
  EXPECT_EQ(map.stateAt(expected + Eigen::Vector3d(0.02, 0, 0)), Occupancy::unknown);
}

// The cloud of a real TUM frame, put through the TUM ground-truth pose (an optical-frame camera
// pose, composed with the optical rotation), lands where TUM's own formula
// p_world = T_world_cam · K⁻¹·[u v 1]ᵀ·d puts it: every sampled pixel's voxel is occupied, or
// its neighbour is (a voxel boundary between the two float paths).
TEST(InsertObservation, TumFrameLandsWhereTumsFormulaPutsIt) {
  const cv::Mat raw = test::tumDepthImage(0);
  Observation3DRangeScan obs = test::tumDepthObservation(0);
  // groundtruth.txt row 1305031229.5232 (tx ty tz qx qy qz qw), 5 ms before the frame.
  const Pose3D world_cam = Pose3D::FromQuaternion(1.3001, 0.6882, 1.5745, -0.4843, 0.6818, 0.5482, -0.0115);
  const Pose3D robot = world_cam + opticalFrameInSensorFrame().inverse();
  auto map = octree(0.05);
  insertObservationInto(map, obs, &robot);
  int checked = 0, matched = 0;
  for (int r = 0; r < 480; r += 23) {
    for (int c = 0; c < 640; c += 29) {
      const double d = raw.at<std::uint16_t>(r, c) / 5000.0;
      if (d <= 0) continue;
      const Eigen::Vector3d p = world_cam.composePoint({(c - 319.5) * d / 525, (r - 239.5) * d / 525, d});
      ++checked;
      bool found = false;
      for (int dx = -1; dx <= 1 && !found; ++dx)
        for (int dy = -1; dy <= 1 && !found; ++dy)
          for (int dz = -1; dz <= 1 && !found; ++dz)
            found = map.stateAt(p + 0.05 * Eigen::Vector3d(dx, dy, dz)) == Occupancy::occupied;
      matched += found;
    }
  }
  ASSERT_GT(checked, 200);
  EXPECT_EQ(matched, checked);
}

namespace {

/// A tilted 40×30 depth camera looking at a slanted wall, with a hole.
Observation3DRangeScan depthObservation() {
  Observation3DRangeScan obs;
  obs.hasRangeImage = true;
  obs.range_is_depth = true;
  obs.cameraParams.fx = obs.cameraParams.fy = 30;
  obs.cameraParams.cx = 19.5, obs.cameraParams.cy = 14.5;
  obs.rangeImage_setSize(30, 40);
  for (int r = 0; r < 30; ++r)
    for (int c = 0; c < 40; ++c) obs.rangeImage(r, c) = 1.5f + 0.02f * float(c);
  obs.rangeImage(3, 4) = 0;
  obs.sensorPose = Pose3D(0.1, 0.0, 0.5, 0.2, 0.1, 0.0);
  return obs;
}

std::map<std::tuple<int, int, int>, float> voxelsOf(const VoxelMap& map) {
  std::map<std::tuple<int, int, int>, float> out;
  map.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) { out[{i.x(), i.y(), i.z()}] = v.log_odds; });
  return out;
}

}  // namespace

// A voxel map that asks for projective insertion gets the range image whole: the same voxels as
// calling insertDepthImage with T_map_sensor = mapOrigin⁻¹ ⊕ robot ⊕ sensor by hand.
TEST(InsertObservation, ProjectiveVoxelMapTakesTheRangeImageWhole) {
  OccupancyOptions o;
  o.resolution = 0.05;
  const Eigen::Vector3d origin(0.3, -0.2, 0.1);
  VoxelMap through({o, true, false, 0, VoxelInsertion::projective}, origin), by_hand({o}, origin);
  const Observation3DRangeScan obs = depthObservation();
  const Pose3D robot(1.0, 2.0, 0.0, 0.5, 0, 0);
  ObservationInsertStats stats;
  ASSERT_TRUE(insertObservationInto(through, obs, &robot, {}, &stats));
  DepthImageView view;
  view.depth_m = obs.rangeImage.data();
  view.rows = 30, view.cols = 40;
  view.fx = view.fy = 30, view.cx = 19.5, view.cy = 14.5;
  view.T_map_sensor = Pose3D(-origin.x(), -origin.y(), -origin.z()) + robot + obs.sensorPose;
  by_hand.insertDepthImage(view);
  EXPECT_GT(through.knownVoxelCount(), 1000u);
  EXPECT_EQ(voxelsOf(through), voxelsOf(by_hand));
  EXPECT_EQ(stats.scan.points, 30u * 40u - 1);
  EXPECT_EQ(stats.scan.invalid, 1u);
  EXPECT_EQ(stats.map.points, 30u * 40u - 1);
  // Ray casting the same observation marks (mostly) the same surface.
  VoxelMap cast({o}, origin);
  insertObservationInto(cast, obs, &robot);
  EXPECT_NE(voxelsOf(cast), voxelsOf(through));
  EXPECT_EQ(cast.stateAt(robot.composePoint(obs.sensorPose.composePoint({1.0, 0.0, 0.0})) - origin), Occupancy::free);
  EXPECT_EQ(through.stateAt(robot.composePoint(obs.sensorPose.composePoint({1.0, 0.0, 0.0})) - origin), Occupancy::free);
}

// A camera whose image y axis points up (fy < 0, as in some published RGB-D benchmarks)
// projects by the same formula: its map equals that of the row-flipped image with fy > 0 and the
// principal point flipped with it, by ray casting and by projective insertion.
TEST(InsertObservation, NegativeFocalLengthIsTheFlippedImage) {
  Observation3DRangeScan up = depthObservation();
  for (int r = 0; r < 30; ++r)
    for (int c = 0; c < 40; ++c) up.rangeImage(r, c) = 1.5f + 0.02f * float(c) + 0.013f * float(r);
  up.rangeImage(3, 4) = 0;
  up.cameraParams.fy = -30;
  up.cameraParams.cy = 13.25;
  Observation3DRangeScan down = up;
  down.rangeImage = up.rangeImage.colwise().reverse();
  down.cameraParams.fy = 30;
  down.cameraParams.cy = 29 - 13.25;
  const Pose3D robot(0.5, -0.3, 0.0, 0.4, 0, 0);
  for (const VoxelInsertion insertion : {VoxelInsertion::ray_casting, VoxelInsertion::projective}) {
    SCOPED_TRACE(insertion == VoxelInsertion::projective ? "projective" : "ray casting");
    OccupancyOptions o;
    o.resolution = 0.05;
    VoxelMap a({o, true, false, 0, insertion}), b({o, true, false, 0, insertion});
    ASSERT_TRUE(insertObservationInto(a, up, &robot));
    ASSERT_TRUE(insertObservationInto(b, down, &robot));
    EXPECT_GT(a.knownVoxelCount(), 1000u);
    EXPECT_EQ(voxelsOf(a), voxelsOf(b));
  }
  // Only what cannot project is refused.
  Observation3DRangeScan zero = up;
  zero.cameraParams.fy = 0;
  VoxelMap map({OccupancyOptions{}});
  EXPECT_THROW(insertObservationInto(map, zero, &robot), std::invalid_argument);
}

// Every pixel without a return (zero, NaN, inf) is counted invalid, on every insertion path.
TEST(InsertObservation, InvalidPixelsAreCountedOnEveryPath) {
  Observation3DRangeScan obs = depthObservation();  // one zero pixel
  obs.rangeImage(5, 6) = std::numeric_limits<float>::quiet_NaN();
  obs.rangeImage(7, 8) = std::numeric_limits<float>::infinity();
  obs.rangeImage(9, 10) = -1.0f;
  obs.stdError = 0.02f;
  OccupancyOptions o;
  o.resolution = 0.05;
  OccupancyOptions ranged = o;
  ranged.sensor_model = SensorModel::range_uncertainty;
  struct Path {
    const char* name;
    VoxelMapOptions options;
  };
  for (const Path& path : {Path{"projection into the scan", {o}}, Path{"projection with sigma", {ranged}},
                           Path{"projective", {o, true, false, 0, VoxelInsertion::projective}}}) {
    SCOPED_TRACE(path.name);
    VoxelMap map(path.options);
    ObservationInsertStats stats;
    ASSERT_TRUE(insertObservationInto(map, obs, nullptr, {}, &stats));
    EXPECT_EQ(stats.scan.invalid, 4u);
    EXPECT_EQ(stats.scan.points, 30u * 40u - 4);
  }
  // An observation's own points: (0,0,0), NaN and inf points.
  Observation3DRangeScan points = obs;
  points.project3DPointsFromDepthImage();
  points.points3D_x.push_back(0), points.points3D_y.push_back(0), points.points3D_z.push_back(0);
  points.points3D_x.push_back(std::numeric_limits<float>::quiet_NaN()), points.points3D_y.push_back(1), points.points3D_z.push_back(1);
  points.points3D_idxs_x.clear(), points.points3D_idxs_y.clear();
  VoxelMap map({o});
  ObservationInsertStats stats;
  ASSERT_TRUE(insertObservationInto(map, points, nullptr, {}, &stats));
  EXPECT_EQ(stats.scan.invalid, 2u);
}

TEST(InsertObservation, ProjectiveInsertionRefusesWhatItCannotProject) {
  OccupancyOptions o;
  o.resolution = 0.05;
  VoxelMap map({o, true, false, 0, VoxelInsertion::projective});
  const auto points = pointObservation({{1.0f, 0.0f, 0.0f}});
  EXPECT_THROW(insertObservationInto(map, points, nullptr), std::invalid_argument);
  Observation3DRangeScan distorted = depthObservation();
  distorted.cameraParams.distortion = DistortionModel::plumb_bob;
  distorted.cameraParams.dist[0] = 0.1;
  EXPECT_THROW(insertObservationInto(map, distorted, nullptr), std::invalid_argument);
  EXPECT_EQ(map.knownVoxelCount(), 0u);
}
