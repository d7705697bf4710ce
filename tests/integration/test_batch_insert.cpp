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

TEST(BatchInsert, SameVoxelMapForOneAndTwoThreads) {
  const Frames f = frames();
  OccupancyOptions o;
  o.resolution = 0.05;
  VoxelMap one({o, true, false, 1}), two({o, true, false, 2});
  BatchInsertOptions b1, b2;
  b1.threads = 1;
  b2.threads = 2;
  insertObservations(one, std::span(f.observations), std::span(f.poses), b1);
  insertObservations(two, std::span(f.observations), std::span(f.poses), b2);
  std::map<std::tuple<int, int, int>, std::pair<float, int>> a, b;
  one.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) { a[{i.x(), i.y(), i.z()}] = {v.log_odds, v.hit_count}; });
  two.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) { b[{i.x(), i.y(), i.z()}] = {v.log_odds, v.hit_count}; });
  EXPECT_EQ(a, b);
  EXPECT_GT(a.size(), 10000u);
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
