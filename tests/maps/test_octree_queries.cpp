#include <SyntheticScenes.h>
#include <rangemap/maps/OccupancyOctree.h>

#include <gtest/gtest.h>

using namespace rangemap;

// A known scene: the room scan from inside; walls at x = ±4.97, y = ±3.97, floor z = 0.03, ceiling
// 2.97 (inside voxels, not on their borders).
TEST(OctreeQueries, KnownRoom) {
  OccupancyOptions o;
  o.resolution = 0.1;
  OccupancyOctree map(o);
  const Scan scan = test::roomScan({0.0f, 0.0f, 1.5f}, 4.97f, 3.97f, 2.97f, 360, 120, 0.03f);
  map.insertScan(scan);
  map.insertScan(scan);
  EXPECT_EQ(map.stateAt({0.0, 0.0, 1.5}), Occupancy::free);
  EXPECT_EQ(map.stateAt({10.0, 0.0, 1.5}), Occupancy::unknown);
  const auto p = map.occupancyAt({4.95, 0.0, 1.5});
  ASSERT_TRUE(p.has_value());
  EXPECT_GT(*p, 0.5);
  // A ray along +X from the centre stops at the wall voxel x ∈ [4.9, 5.0).
  const auto hit = map.castRay({0.0, 0.05, 1.55}, {1, 0, 0}, -1);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->x(), 4.95, 0.051);
  EXPECT_FALSE(map.castRay({0.0, 0.05, 1.55}, {1, 0, 0}, 3.0).has_value());  // wall is beyond 3 m
  // Occupied leaves in a box around the floor's centre are all at floor height.
  std::size_t n = 0;
  map.forEachOccupiedInBox({-1, -1, -0.2}, {1, 1, 0.2}, [&](const Eigen::Vector3d& c, double size, double prob) {
    EXPECT_LT(std::abs(c.z() - 0.05), 0.051 + size / 2);
    EXPECT_GT(prob, 0.5);
    ++n;
  });
  EXPECT_GT(n, 50u);
  EXPECT_GT(map.memoryUsage(), 0u);
}

TEST(OctreeQueries, OutOfKeyRangePointsAreDroppedAndCounted) {
  OccupancyOptions o;
  o.resolution = 0.01;  // key range ±327.68 m
  OccupancyOctree map(o);
  Scan scan;
  scan.points = {Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(500, 0, 0)};
  InsertStats stats;
  map.insertScan(scan, &stats);
  EXPECT_EQ(stats.out_of_bounds, 1u);
  EXPECT_EQ(stats.occupied_updates, 1u);
}
