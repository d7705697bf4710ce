// map-build on planar MRPT logs, end to end, against a pipeline with no rangemap code in it:
// MRPT 2.5.8 reads the log (simplemap keyframe poses, or its rawlog's odometry composed as its
// tools compose it) and turns each 2D scan into sensor-frame points, the careful user composes
// them with robot ⊕ sensor pose in double and rounds once to float, and OctoMap's
// insertPointCloud builds the tree from the sensor's position.
#include "MapBuildRunner.h"
#include "MrptDeadReckoning.h"

#include <TestData.h>
#include <rangemap/observation/io/RawlogReader.h>

#include <mrpt/maps/CSimpleMap.h>
#include <mrpt/maps/CSimplePointsMap.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <memory>

using namespace rangemap;
using namespace rangemap::test;
using ::testing::HasSubstr;

namespace {

/// MRPT's sensor-frame points of a scan's valid rays (its look-up table, no 2 cm decimation),
/// posed by robot ⊕ sensorPose in double and rounded once.
octomap::Pointcloud mrptPointsPosed(const mrpt::obs::CObservation2DRangeScan& scan, const mrpt::poses::CPose3D& robot) {
  mrpt::obs::CObservation2DRangeScan in_sensor_frame = scan;
  in_sensor_frame.sensorPose = mrpt::poses::CPose3D();
  mrpt::maps::CSimplePointsMap points;
  points.insertionOptions.minDistBetweenLaserPoints = 0;
  points.loadFromRangeScan(in_sensor_frame);
  const mrpt::poses::CPose3D sensor = robot + scan.sensorPose;
  octomap::Pointcloud cloud;
  for (std::size_t i = 0; i < points.size(); ++i) {
    float x, y, z;
    points.getPoint(i, x, y, z);
    double wx, wy, wz;
    sensor.composePoint(double(x), double(y), double(z), wx, wy, wz);
    cloud.push_back(float(wx), float(wy), float(wz));
  }
  return cloud;
}

octomap::point3d sensorPosition(const mrpt::obs::CObservation2DRangeScan& scan, const mrpt::poses::CPose3D& robot) {
  const mrpt::poses::CPose3D sensor = robot + scan.sensorPose;
  return octomap::point3d(float(sensor.x()), float(sensor.y()), float(sensor.z()));
}

/// Those points into OctoMap from the sensor's position.
void insertWithMrptAndOctomap(const mrpt::obs::CObservation2DRangeScan& scan, const mrpt::poses::CPose3D& robot,
                              octomap::OcTree& tree) {
  tree.insertPointCloud(mrptPointsPosed(scan, robot), sensorPosition(scan, robot), -1, false, false);
}

/// map-build's .ot against the reference tree: every leaf and every log-odds.
void expectSameTree(const std::string& ot, const octomap::OcTree& reference, std::size_t min_leaves) {
  std::unique_ptr<octomap::AbstractOcTree> read(octomap::AbstractOcTree::read(ot));
  const auto* ours = dynamic_cast<octomap::OcTree*>(read.get());
  ASSERT_NE(ours, nullptr);
  std::size_t differing = 0, n = 0;
  for (auto it = reference.begin_leafs(), end = reference.end_leafs(); it != end; ++it, ++n) {
    const octomap::OcTreeNode* node = ours->search(it.getKey(), it.getDepth());
    differing += !node || node->getLogOdds() != it->getLogOdds();
  }
  EXPECT_GT(n, min_leaves);
  EXPECT_EQ(differing, 0u) << "of " << n << " leaves";
  EXPECT_EQ(ours->getNumLeafNodes(), reference.getNumLeafNodes());
}

}  // namespace

TEST(MrptMapBuild, SimplemapToOctomapExactIsMrptPlusOctomap) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/localization_demo.simplemap.gz");
  TempDir dir;
  const auto r = mapBuild({path.string(), "--octomap-exact", "--resolution", "0.05", "-o", dir.str("m.ot")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("72 frames used of 72 read"));
  mrpt::maps::CSimpleMap simplemap;
  ASSERT_TRUE(simplemap.loadFromFile(path.string()));
  octomap::OcTree reference(0.05);
  for (std::size_t k = 0; k < simplemap.size(); ++k) {
    const auto& [pdf, sf] = simplemap.getAsPair(k);
    insertWithMrptAndOctomap(*sf->getObservationByClass<mrpt::obs::CObservation2DRangeScan>(), pdf->getMeanVal(), reference);
  }
  expectSameTree(dir.str("m.ot"), reference, 20000);
}

// The scan before the first odometry action has no pose and is skipped, named in the summary.
TEST(MrptMapBuild, RawlogWithItsOdometryIsMrptsDeadReckoningPlusOctomap) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/2006-01ENE-21-SENA_Telecom_Faculty_one_loop_only.rawlog");
  TempDir dir;
  const auto r = mapBuild({path.string(), "--poses", "odometry", "--octomap-exact", "--resolution", "0.1", "-o", dir.str("m.ot")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("224 frames used of 225 read"));
  EXPECT_THAT(r.err, HasSubstr("skipped 1: no pose: before the log's first odometry"));
  const MrptDeadReckoning log = readDeadReckoningWithMrpt(path.string());
  ASSERT_EQ(log.scans.size(), 225u);
  octomap::OcTree reference(0.1);
  for (std::size_t k = 1; k < log.scans.size(); ++k) insertWithMrptAndOctomap(*log.scans[k], log.poses[k], reference);
  expectSameTree(dir.str("m.ot"), reference, 20000);
}

/// MRPT's grid rule for a scan's rays without a return, written out again: half the last valid
/// range, never beyond `limit`, `limit` standing in before the first valid ray.
std::vector<float> freeLengthsAsMrptsGrid(const mrpt::obs::CObservation2DRangeScan& scan, float limit) {
  std::vector<float> lengths(scan.getScanSize(), 0.0f);
  float last_valid = limit;
  for (std::size_t i = 0; i < scan.getScanSize(); ++i) {
    if (scan.getScanRangeValidity(i)) {
      last_valid = scan.getScanRange(i);
    } else {
      lengths[i] = std::min(limit, 0.5f * last_valid);
    }
  }
  return lengths;
}

/// OctoMap's insertPointCloud of the scan's points with max range, plus the keys computeRayKeys
/// gives from the sensor to each free ray's end (MRPT's look-up-table point at the free length,
/// posed as the points are; cut at max range as OctoMap cuts a ray), occupied winning.
void insertWithFreeRays(const mrpt::obs::CObservation2DRangeScan& scan, const mrpt::poses::CPose3D& robot, float max_range,
                        octomap::OcTree& tree) {
  mrpt::obs::CObservation2DRangeScan free_rays = scan;
  const std::vector<float> lengths = freeLengthsAsMrptsGrid(scan, max_range);
  for (std::size_t i = 0; i < scan.getScanSize(); ++i) {
    free_rays.setScanRange(i, lengths[i]);
    free_rays.setScanRangeValidity(i, lengths[i] > 0.0f);
  }
  const octomap::point3d origin = sensorPosition(scan, robot);
  octomap::KeySet free, occupied;
  tree.computeUpdate(mrptPointsPosed(scan, robot), origin, free, occupied, max_range);
  octomap::KeyRay ray;
  for (const octomap::point3d& end : mrptPointsPosed(free_rays, robot)) {
    const octomap::point3d cut = (end - origin).norm() > max_range ? origin + (end - origin).normalized() * max_range : end;
    if (!tree.computeRayKeys(origin, cut, ray)) continue;
    for (const octomap::OcTreeKey& k : ray) {
      if (!occupied.count(k)) free.insert(k);
    }
  }
  for (const auto& k : free) tree.updateNode(k, false, false);
  for (const auto& k : occupied) tree.updateNode(k, true, false);
}

// --free-no-return: SENA's rays without a return clear space as MRPT's occupancy grids clear it;
// the tree is OctoMap's of the points plus those rays.
TEST(MrptMapBuild, RaysWithoutAReturnClearAsInMrptsGrids) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/2006-01ENE-21-SENA_Telecom_Faculty_one_loop_only.rawlog");
  TempDir dir;
  const auto r = mapBuild({path.string(), "--poses", "odometry", "--octomap-exact", "--free-no-return", "--max-range", "15",
                           "--resolution", "0.1", "--stats", dir.str("stats.json"), "-o", dir.str("m.ot")});
  ASSERT_EQ(r.code, 0) << r.err;
  const MrptDeadReckoning log = readDeadReckoningWithMrpt(path.string());
  octomap::OcTree reference(0.1);
  std::size_t invalid = 0;
  for (std::size_t k = 1; k < log.scans.size(); ++k) {
    insertWithFreeRays(*log.scans[k], log.poses[k], 15.0f, reference);
    for (std::size_t i = 0; i < log.scans[k]->getScanSize(); ++i) invalid += !log.scans[k]->getScanRangeValidity(i);
  }
  EXPECT_GT(invalid, 1000u);
  std::ifstream stats(dir.str("stats.json"));
  EXPECT_EQ(nlohmann::json::parse(stats)["free_rays"].get<std::size_t>(), invalid);
  expectSameTree(dir.str("m.ot"), reference, 20000);
}

TEST(MrptMapBuild, OdometryPosesNeedARawlogWithOdometry) {
  TempDir dir;
  const auto tum = mapBuild({shippedTum(), "--poses", "odometry", "-o", dir.str("m.bt")});
  EXPECT_EQ(tum.code, 2) << tum.err;
  EXPECT_THAT(tum.err, HasSubstr("--poses odometry needs an MRPT rawlog"));
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/tests_rgbd.rawlog");
  const auto none = mapBuild({path.string(), "--poses", "odometry", "-o", dir.str("m.bt")});
  EXPECT_EQ(none.code, 1) << none.err;
  EXPECT_THAT(none.err, HasSubstr("no frame could be used (1 read: 1 no pose: before the log's first odometry)"));
  EXPECT_FALSE(std::filesystem::exists(dir.str("m.bt")));
}

// A Velodyne scan reaches the map with every return (22,591 on MRPT's VLP-16 sample, where MRPT's
// own geometry keeps 11,305; its points are checked against MRPT's in test_mrpt_planar): the
// tree is OctoMap's of those sensor-frame points posed by the sensor pose.
TEST(MrptMapBuild, VelodyneRawlogToOctomapExactTakesEveryReturn) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/test_velodyne_VLP16.rawlog");
  TempDir dir;
  const auto r = mapBuild({path.string(), "--octomap-exact", "--resolution", "0.1", "-o", dir.str("m.ot")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("points: 22591 inserted"));
  io::RawlogReader reader(path.string());
  const auto scan = std::get<std::shared_ptr<ObservationVelodyneScan>>(reader.nextEntry()->observation);
  const VelodynePoints points = scan->generatePointCloud();
  octomap::Pointcloud cloud;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = scan->sensorPose.composePoint(Eigen::Vector3d(points.x[i], points.y[i], points.z[i]));
    cloud.push_back(float(p.x()), float(p.y()), float(p.z()));
  }
  const Eigen::Vector3d o = scan->sensorPose.translation();
  octomap::OcTree reference(0.1);
  reference.insertPointCloud(cloud, octomap::point3d(float(o.x()), float(o.y()), float(o.z())), -1, false, false);
  expectSameTree(dir.str("m.ot"), reference, 20000);
}

// A planar rotating scan is mapped; the summary names nothing skipped.
TEST(MrptMapBuild, PlanarRotatingScanIsMapped) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/rot_scan_2d.rawlog");
  TempDir dir;
  const auto r = mapBuild({path.string(), "--resolution", "0.05", "-o", dir.str("m.bt")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 frames used of 1 read"));
  EXPECT_THAT(r.err, HasSubstr("points: 359 inserted, 2 invalid"));
  EXPECT_THAT(r.err, ::testing::Not(HasSubstr("not projected")));
}
