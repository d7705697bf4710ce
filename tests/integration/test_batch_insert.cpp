#include <TumFrames.h>
#include <TestData.h>
#include <rangemap/integration/BatchInsert.h>
#include <rangemap/maps/ColourOctree.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/VoxelMap.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <map>

using namespace rangemap;

namespace {

struct Frames {
  std::vector<std::shared_ptr<const Observation3DRangeScan>> observations;
  std::vector<Pose3D> poses;
};

Frames frames() {
  Frames f;
  for (int i = 0; i < 4; ++i) {
    f.observations.push_back(std::make_shared<const Observation3DRangeScan>(test::tumDepthObservation(i)));
    f.poses.emplace_back(1.3 + 0.01 * i, 0.6, 1.5, 0.05 * i, 0.3, 0.02 * i);
  }
  return f;
}

template <class Map>
std::map<std::tuple<int, int, int, int>, float> leavesOf(const Map& m) {
  std::map<std::tuple<int, int, int, int>, float> out;
  for (auto it = m.octree().begin_leafs(), end = m.octree().end_leafs(); it != end; ++it) {
    const auto k = it.getKey();
    out[{k[0], k[1], k[2], int(it.getDepth())}] = it->getLogOdds();
  }
  return out;
}

}  // namespace

TEST(BatchInsert, SameOctreeForOneAndTwoThreadsAndSameAsOneByOne) {
  const Frames f = frames();
  OccupancyOptions o;
  o.resolution = 0.05;
  OccupancyOctree one({o}), two({o}), sequential({o});
  BatchInsertOptions b1, b2;
  b1.threads = 1;
  b2.threads = 2;
  const auto s1 = insertObservations(one, std::span(f.observations), std::span(f.poses), b1);
  const auto s2 = insertObservations(two, std::span(f.observations), std::span(f.poses), b2);
  for (std::size_t i = 0; i < f.poses.size(); ++i) insertObservationInto(sequential, *f.observations[i], &f.poses[i]);
  EXPECT_EQ(leavesOf(one), leavesOf(two));
  EXPECT_EQ(leavesOf(one), leavesOf(sequential));
  EXPECT_EQ(s1.scan.points, s2.scan.points);
  EXPECT_GT(s1.scan.points, 800000u);
  EXPECT_EQ(s1.map.occupied_updates, s2.map.occupied_updates);
}

// Batch insertion finds each scan's distinct ray ends where it builds the scan, a band of rows
// at a time (Scan::end_voxels); one-by-one insertion leaves them to the map. Both must give the
// same voxels and statistics, with and without a max range that cuts rays.
TEST(BatchInsert, SameVoxelMapForOneAndTwoThreadsAndSameAsOneByOne) {
  const Frames f = frames();
  const auto contentsOf = [](const VoxelMap& m) {
    std::map<std::tuple<int, int, int>, std::pair<float, int>> out;
    m.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) { out[{i.x(), i.y(), i.z()}] = {v.log_odds, v.hit_count}; });
    return out;
  };
  for (const double max_range : {-1.0, 2.0}) {
    SCOPED_TRACE("max range " + std::to_string(max_range));
    OccupancyOptions o;
    o.resolution = 0.05;
    o.max_range_m = max_range;
    VoxelMap one({o, true, false, 1}), two({o, true, false, 2}), sequential({o, true, false, 2});
    BatchInsertOptions b1, b2;
    b1.threads = 1;
    b2.threads = 2;
    const auto s1 = insertObservations(one, std::span(f.observations), std::span(f.poses), b1);
    const auto s2 = insertObservations(two, std::span(f.observations), std::span(f.poses), b2);
    ObservationInsertStats s3;
    for (std::size_t i = 0; i < f.poses.size(); ++i) insertObservationInto(sequential, *f.observations[i], &f.poses[i], {}, &s3);
    const auto a = contentsOf(one);
    EXPECT_EQ(a, contentsOf(two));
    EXPECT_EQ(a, contentsOf(sequential));
    EXPECT_GT(a.size(), 5000u);
    for (const ObservationInsertStats* s : {&s2, static_cast<const ObservationInsertStats*>(&s3)}) {
      EXPECT_EQ(s->map.points, s1.map.points);
      EXPECT_EQ(s->map.out_of_bounds, s1.map.out_of_bounds);
      EXPECT_EQ(s->map.clipped, s1.map.clipped);
      EXPECT_EQ(s->map.free_updates, s1.map.free_updates);
      EXPECT_EQ(s->map.occupied_updates, s1.map.occupied_updates);
    }
    EXPECT_EQ(s1.map.clipped > 0, max_range > 0);
  }
}

// The scans batch insertion builds for a voxel map carry their ends, found on the map's grid,
// whether projected from a range image (a band at a time) or made of the observation's points.
TEST(BatchInsert, ScansBuiltForAVoxelMapCarryTheirEnds) {
  OccupancyOptions o;
  o.resolution = 0.05;
  o.max_range_m = 3.0;
  const VoxelMap map({o});
  ScanFields fields = scanFieldsOf(map);
  fields.end_voxels = endVoxelGridOf(map);
  ASSERT_TRUE(fields.end_voxels);
  Observation3DRangeScan obs = test::tumDepthObservation(0);
  const Pose3D pose(1.3, 0.6, 1.5, 0.05, 0.3, 0.02);
  for (const bool points : {false, true}) {
    if (points) obs.project3DPointsFromDepthImage(true);
    Scan scan;
    buildScan(obs, pose, map.mapOrigin(), fields, {}, scan);
    EXPECT_TRUE(scan.end_voxels.foundFor(scan, *fields.end_voxels)) << (points ? "points" : "range image");
    EXPECT_GT(scan.end_voxels.hitCount(), 1000u);
    buildScan(obs, pose, map.mapOrigin(), scanFieldsOf(map), {}, scan);
    EXPECT_FALSE(scan.end_voxels.started());
  }
  const VoxelMap undiscretized({o, false});
  EXPECT_FALSE(endVoxelGridOf(undiscretized));
}

TEST(BatchInsert, MismatchedLengthsAreAnError) {
  OccupancyOctree map;
  std::vector<std::shared_ptr<const Observation3DRangeScan>> obs(2);
  std::vector<Pose3D> poses(1);
  EXPECT_THROW(insertObservations(map, std::span(obs), std::span(poses)), std::invalid_argument);
}

// Colour from the intensity image reaches a ColourOctree through the integration.
TEST(BatchInsert, ColourOctreeTakesColourFromTheIntensityImage) {
  Observation3DRangeScan obs;
  obs.hasRangeImage = true;
  obs.cameraParams.fx = obs.cameraParams.fy = 20;
  obs.cameraParams.cx = obs.cameraParams.cy = 7.5;
  obs.rangeImage_setSize(16, 16);
  obs.rangeImage.setConstant(1.53f);
  obs.hasIntensityImage = true;
  obs.intensityImage = cv::Mat(16, 16, CV_8UC3, cv::Scalar(30, 60, 90));  // BGR
  OccupancyOptions o;
  o.resolution = 0.05;
  ColourOctree map({o});
  insertObservationInto(map, obs);
  const auto c = map.colourAt({1.53, 0.01, 0.01});
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(*c, (RGB8{90, 60, 30}));
}
