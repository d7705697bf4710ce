#include <rangemap/maps/PointCloudMap.h>

#include <gtest/gtest.h>

#include <random>

using namespace rangemap;

namespace {

Scan line(int n, float spacing) {
  Scan s;
  for (int i = 0; i < n; ++i) s.points.emplace_back(float(i) * spacing, 0.0f, 0.0f);
  return s;
}

}  // namespace

// MRPT's decimation: keep a point farther than minDist from the last point kept, and always
// the scan's last point.
TEST(PointCloudMap, DecimatesByDistanceToTheLastPointKept) {
  PointCloudMap map;  // minDist 0.02 m
  ASSERT_TRUE(map.insertScan(line(11, 0.015f)));  // 0, .015, .03, ... .15
  // Kept: 0, 0.03 (0.03 > 0.02 from 0), 0.06, 0.09, 0.12, 0.15 (last) — 0.015-spaced points in between dropped.
  std::vector<float> xs;
  for (const auto& p : map.points()) xs.push_back(p.x());
  ASSERT_EQ(xs.size(), 6u);
  EXPECT_FLOAT_EQ(xs[1], 0.03f);
  EXPECT_FLOAT_EQ(xs.back(), 0.15f);
  PointCloudMapOptions every;
  every.minDistBetweenLaserPoints = 0;
  PointCloudMap all(every);
  all.insertScan(line(11, 0.015f));
  EXPECT_EQ(all.size(), 11u);
  PointCloudMapOptions planar;
  planar.isPlanarMap = true;
  PointCloudMap p(planar);
  EXPECT_FALSE(p.insertScan(line(3, 1)));
  EXPECT_EQ(p.size(), 0u);
}

TEST(PointCloudMap, FusionMergesNearPointsIn3D) {
  PointCloudMapOptions o;
  o.fuseWithExisting = true;
  o.minDistBetweenLaserPoints = 0.05f;
  PointCloudMap map(o);
  Scan a;
  a.points = {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 0, 0)};
  map.insertScan(a);
  Scan b;
  // Near (0,0,0) in 3D: fused. Same x, y as (1,0,0) but 1 m above: a 2D match would fuse it.
  b.points = {Eigen::Vector3f(0.02f, 0, 0.02f), Eigen::Vector3f(1, 0, 1)};
  map.insertScan(b);
  ASSERT_EQ(map.size(), 3u);
  EXPECT_TRUE(map.points()[0].isApprox(Eigen::Vector3f(0.01f, 0, 0.01f)));
  EXPECT_TRUE(map.points()[2].isApprox(Eigen::Vector3f(1, 0, 1)));
}

// The fusion rule, exactly: MRPT's pairwise mean lets each new point pull the kept one halfway;
// the count-weighted mean is the mean of every point fused so far. Colours follow their points.
TEST(PointCloudMap, FusionRulesAreThePairwiseAndTheCountWeightedMean) {
  for (const PointFusion rule : {PointFusion::pairwise_mean, PointFusion::count_weighted_mean}) {
    SCOPED_TRACE(rule == PointFusion::pairwise_mean ? "pairwise" : "count-weighted");
    PointCloudMapOptions o;
    o.fuseWithExisting = true;
    o.minDistBetweenLaserPoints = 0.05f;
    o.colour = true;
    o.fusion = rule;
    PointCloudMap map(o);
    const float xs[] = {0.0f, 0.02f, 0.04f};
    const std::uint8_t reds[] = {10, 20, 60};
    for (int k = 0; k < 3; ++k) {
      Scan s;
      s.points = {Eigen::Vector3f(xs[k], 0, 0)};
      s.colours = {RGB8{reds[k], 0, 0}};
      map.insertScan(s);
    }
    ASSERT_EQ(map.size(), 1u);
    if (rule == PointFusion::pairwise_mean) {
      EXPECT_NEAR(map.points()[0].x(), (0.5f * (0.0f + 0.02f) + 0.04f) / 2, 1e-7);
      EXPECT_EQ(map.colours()[0], (RGB8{38, 0, 0}));  // (10+20)/2 = 15, then (15+60)/2 rounded up
    } else {
      EXPECT_NEAR(map.points()[0].x(), (0.0f + 0.02f + 0.04f) / 3, 1e-7);
      EXPECT_EQ(map.colours()[0], (RGB8{30, 0, 0}));
    }
  }
}

TEST(PointCloudMap, VoxelDownsamplingGivesCellCentroids) {
  PointCloudMapOptions o;
  o.minDistBetweenLaserPoints = 0;
  o.colour = true;
  PointCloudMap map(o);
  Scan s;
  s.points = {Eigen::Vector3f(0.01f, 0.01f, 0.01f), Eigen::Vector3f(0.03f, 0.03f, 0.03f), Eigen::Vector3f(0.07f, 0.01f, 0.01f),
              Eigen::Vector3f(-0.01f, 0.01f, 0.01f)};
  s.colours = {RGB8{10, 0, 0}, RGB8{20, 0, 0}, RGB8{30, 0, 0}, RGB8{40, 0, 0}};
  map.insertScan(s);
  map.voxelDownsample(0.05);
  ASSERT_EQ(map.size(), 3u);
  // Cells in (z, y, x) order: x cell −1, then 0, then 1.
  EXPECT_TRUE(map.points()[0].isApprox(Eigen::Vector3f(-0.01f, 0.01f, 0.01f)));
  EXPECT_TRUE(map.points()[1].isApprox(Eigen::Vector3f(0.02f, 0.02f, 0.02f)));
  EXPECT_EQ(map.colours()[1], (RGB8{15, 0, 0}));
  EXPECT_THROW(map.voxelDownsample(0), std::invalid_argument);
}
