#include <rangemap/maps/ColourOctree.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/VoxelMap.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace rangemap;

// The ray-casting contract (architecture.md), checked on every occupancy map type through its
// queries. Maps are typed so new map types join by adding them to MapTypes.
template <class Map>
class RayProperties : public ::testing::Test {
 protected:
  static OccupancyOptions options(double max_range = -1) {
    OccupancyOptions o;
    o.resolution = 0.1;
    o.max_range_m = max_range;
    return o;
  }
  static double hitLogOdds() { return logOdds(0.7); }
  static double missLogOdds() { return logOdds(0.4); }
  static float logOddsAt(const Map& map, const Eigen::Vector3d& p) {
    const auto occ = map.occupancyAt(p);
    return occ ? static_cast<float>(std::log(*occ / (1 - *occ))) : NAN;
  }
};

using MapTypes = ::testing::Types<OccupancyOctree, ColourOctree, VoxelMap>;
TYPED_TEST_SUITE(RayProperties, MapTypes);

TYPED_TEST(RayProperties, VoxelsBeforeTheEndAreFreeAndTheEndIsOccupied) {
  TypeParam map({this->options()});
  Scan scan;
  scan.origin = Eigen::Vector3f(0.05f, 0.05f, 0.05f);
  scan.points = {Eigen::Vector3f(2.05f, 0.05f, 0.05f)};
  map.insertScan(scan);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(map.stateAt({0.05 + 0.1 * i, 0.05, 0.05}), Occupancy::free) << "voxel " << i;
    EXPECT_NEAR(this->logOddsAt(map, {0.05 + 0.1 * i, 0.05, 0.05}), this->missLogOdds(), 1e-5);
  }
  EXPECT_EQ(map.stateAt({2.05, 0.05, 0.05}), Occupancy::occupied);
  EXPECT_NEAR(this->logOddsAt(map, {2.05, 0.05, 0.05}), this->hitLogOdds(), 1e-5);
  EXPECT_EQ(map.stateAt({2.15, 0.05, 0.05}), Occupancy::unknown);
  EXPECT_EQ(map.stateAt({0.05, 0.15, 0.05}), Occupancy::unknown);
}

TYPED_TEST(RayProperties, RaysBeyondMaxRangeAreCutAndFreeOnly) {
  TypeParam map({this->options(1.0)});
  Scan scan;
  scan.origin = Eigen::Vector3f(0.05f, 0.05f, 0.05f);
  scan.points = {Eigen::Vector3f(3.05f, 0.05f, 0.05f)};
  InsertStats stats;
  map.insertScan(scan, &stats);
  EXPECT_EQ(stats.clipped, 1u);
  EXPECT_EQ(stats.occupied_updates, 0u);
  EXPECT_EQ(map.stateAt({0.55, 0.05, 0.05}), Occupancy::free);
  EXPECT_NE(map.stateAt({3.05, 0.05, 0.05}), Occupancy::occupied);
  EXPECT_EQ(map.stateAt({1.55, 0.05, 0.05}), Occupancy::unknown);  // nothing past the cut
  EXPECT_EQ(map.stateAt({3.05, 0.05, 0.05}), Occupancy::unknown);
}

TYPED_TEST(RayProperties, EachVoxelIsUpdatedAtMostOncePerScan) {
  TypeParam map({this->options()});
  Scan scan;
  scan.origin = Eigen::Vector3f(0.05f, 0.05f, 0.05f);
  for (int i = 0; i < 50; ++i) scan.points.emplace_back(1.01f + 0.001f * float(i), 0.05f, 0.05f);  // one voxel
  map.insertScan(scan);
  EXPECT_NEAR(this->logOddsAt(map, {1.05, 0.05, 0.05}), this->hitLogOdds(), 1e-5);
  EXPECT_NEAR(this->logOddsAt(map, {0.45, 0.05, 0.05}), this->missLogOdds(), 1e-5);
  map.insertScan(scan);  // a second scan is a second update
  EXPECT_NEAR(this->logOddsAt(map, {1.05, 0.05, 0.05}), 2 * this->hitLogOdds(), 1e-5);
}

TYPED_TEST(RayProperties, OccupiedWinsOverFree) {
  TypeParam map({this->options()});
  Scan scan;
  scan.origin = Eigen::Vector3f(0.05f, 0.05f, 0.05f);
  // The second ray passes through the first ray's end voxel.
  scan.points = {Eigen::Vector3f(1.05f, 0.05f, 0.05f), Eigen::Vector3f(2.05f, 0.05f, 0.05f)};
  map.insertScan(scan);
  EXPECT_EQ(map.stateAt({1.05, 0.05, 0.05}), Occupancy::occupied);
  EXPECT_NEAR(this->logOddsAt(map, {1.05, 0.05, 0.05}), this->hitLogOdds(), 1e-5);
  EXPECT_EQ(map.stateAt({1.55, 0.05, 0.05}), Occupancy::free);
}

TYPED_TEST(RayProperties, ClampingFollowsTheOptions) {
  TypeParam map({this->options()});
  Scan scan;
  scan.origin = Eigen::Vector3f(0.05f, 0.05f, 0.05f);
  scan.points = {Eigen::Vector3f(1.05f, 0.05f, 0.05f)};
  for (int i = 0; i < 20; ++i) map.insertScan(scan);
  EXPECT_NEAR(this->logOddsAt(map, {1.05, 0.05, 0.05}), logOdds(0.971), 1e-4);
  EXPECT_NEAR(this->logOddsAt(map, {0.55, 0.05, 0.05}), logOdds(0.1192), 1e-4);
}
