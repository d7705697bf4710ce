#include <KittiScans.h>
#include <OctoMapClouds.h>
#include <SyntheticScenes.h>
#include <TestData.h>
#include <TumFrames.h>
#include <rangemap/maps/OccupancyOctree.h>

#include <KernelLevelGuard.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <stdexcept>
#include <cstdio>
#include <string>
#include <tuple>
#include <vector>

using namespace rangemap;

namespace {

using Leaf = std::tuple<unsigned, unsigned, unsigned, unsigned, float>;  // key, depth, log-odds

std::vector<Leaf> leaves(const octomap::OcTree& tree) {
  std::vector<Leaf> out;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey k = it.getKey();
    out.emplace_back(k[0], k[1], k[2], it.getDepth(), it->getLogOdds());
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// The kernel levels that change how the octree update walks rays, as far as this CPU runs them.
std::vector<KernelLevel> kernelLevels() {
  const auto out = test::levelsThisCpuRuns({KernelLevel::scalar, KernelLevel::avx512});
  if (!test::cpuRuns(KernelLevel::avx512)) {
    std::printf("note: this CPU has no AVX-512; the vector ray walkers are not checked\n");
  }
  return out;
}

void expectParityWith(const std::vector<Scan>& scans, double resolution, double max_range, bool discretize);

/// Inserts the scans both ways and expects identical leaves and log-odds, with every walker.
void expectParity(const std::vector<Scan>& scans, double resolution, double max_range, bool discretize) {
  for (const KernelLevel level : kernelLevels()) {
    SCOPED_TRACE(std::string(kernelLevelName(level)) + " kernels");
    const test::ScopedKernelLevel scope(level);
    expectParityWith(scans, resolution, max_range, discretize);
  }
}

void expectParityWith(const std::vector<Scan>& scans, double resolution, double max_range, bool discretize) {
  OccupancyOptions options;
  options.resolution = resolution;
  options.max_range_m = max_range;
  OccupancyOctree ours({options, discretize});
  octomap::OcTree reference(resolution);
  for (const Scan& scan : scans) {
    ours.insertScan(scan);
    reference.insertPointCloud(test::toOctomapCloud(scan), test::octomapOrigin(scan), max_range, /*lazy_eval=*/false, discretize);
  }
  const auto a = leaves(ours.octree()), b = leaves(reference);
  ASSERT_GT(b.size(), 100u);
  EXPECT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b) << "leaves differ (resolution " << resolution << ", max_range " << max_range
                      << ", discretize " << discretize << ")";
  EXPECT_EQ(ours.octree().size(), reference.size());
}

std::vector<Scan> roomScans() {
  return {test::roomScan({0.3f, -0.2f, 1.2f}, 5.0f, 4.0f, 3.0f, 180, 60),
          test::roomScan({-1.1f, 0.9f, 1.5f}, 5.0f, 4.0f, 3.0f, 150, 50)};
}

}  // namespace

TEST(OctreeParity, SyntheticRoomWithLongRays) { expectParity(roomScans(), 0.05, -1.0, false); }
TEST(OctreeParity, SyntheticRoomDiscretized) { expectParity(roomScans(), 0.05, -1.0, true); }
TEST(OctreeParity, SyntheticRoomWithMaxRangeCut) { expectParity(roomScans(), 0.05, 3.0, false); }
TEST(OctreeParity, SyntheticRoomMaxRangeDiscretized) { expectParity(roomScans(), 0.1, 2.5, true); }
TEST(OctreeParity, RealTumFrames) { expectParity(test::tumScans({.frames = 3, .stride = 2}), 0.05, -1.0, false); }
TEST(OctreeParity, RealTumFramesDiscretized) { expectParity(test::tumScans({.frames = 3, .stride = 1}), 0.05, -1.0, true); }
TEST(OctreeParity, RealTumFramesMaxRangeAt2cm) { expectParity(test::tumScans({.frames = 2, .stride = 4}), 0.02, 1.5, false); }

// Long LiDAR-like rays in a hall far larger than a dense bit set holds (1200 × 1200 × 120 voxels
// at 5 cm): the scan's free voxels go into the sparse block layout, walked by the same kernels.
TEST(OctreeParity, LongRaysOverSparseBlocks) {
  expectParity({test::roomScan({1.3f, -2.1f, 1.7f}, 30.0f, 30.0f, 6.0f, 90, 24)}, 0.05, -1.0, false);
}

// A room whose walls lie in the last voxels of the key range (±1638.4 m at 5 cm): the bit set's
// box is clamped there, so walks reaching its edge are stepped by key (their 16-bit keys may
// wrap, as OctoMap's do), the others by bit number.
TEST(OctreeParity, RoomAtTheEdgeOfTheKeyRange) {
  const Eigen::Vector3f corner(1635.9f, -1636.4f, 0.0f);
  Scan scan = test::roomScan({0.3f, -0.2f, 1.2f}, 2.48f, 1.97f, 3.0f, 150, 50);
  scan.origin += corner;
  for (Eigen::Vector3f& p : scan.points) p += corner;
  expectParity({scan}, 0.05, -1.0, false);
}

// A recorded KITTI Velodyne scan (every tenth point, rays up to 80 m at 0.1 m: sparse blocks).
TEST(OctreeParity, RecordedKittiScan) {
  const Scan full = test::kittiVelodyneScan("000094");
  if (full.points.empty()) GTEST_SKIP() << "shared KITTI scans not found beside the checkout; not checked";
  Scan scan;
  scan.origin = full.origin;
  for (std::size_t i = 0; i < full.points.size(); i += 10) scan.points.push_back(full.points[i]);
  expectParity({scan}, 0.1, -1.0, false);
}

TEST(OctreeParity, SameTreeForAnyThreadCount) {
  const auto scans = roomScans();
  OccupancyOptions options;
  options.resolution = 0.05;
  OccupancyOctree one({options, false, 1}), two({options, false, 2});
  for (const Scan& s : scans) {
    one.insertScan(s);
    two.insertScan(s);
  }
  EXPECT_EQ(leaves(one.octree()), leaves(two.octree()));
}

// Many scans over the same space drive voxels into the clamping bounds (OctoMap's early abort)
// and whole regions into pruned nodes that later scans expand again: the batched tree update
// must still end with OctoMap's leaves.
TEST(OctreeParity, RepeatedScansWithClampingAndPruning) {
  std::vector<Scan> scans;
  for (int i = 0; i < 12; ++i) {
    scans.push_back(test::roomScan({0.3f + 0.02f * float(i % 3), -0.2f, 1.2f}, 2.0f, 1.5f, 2.0f, 90, 40));
  }
  expectParity(scans, 0.1, -1.0, false);
  expectParity(scans, 0.1, 1.5, true);
}

// graph2tree -compressML: after every scan the tree goes to its maximum likelihood and is pruned,
// so each later scan lands on clamping bounds and on large pruned nodes it must expand again.
TEST(OctreeParity, MaximumLikelihoodAfterEveryScan) {
  std::vector<Scan> scans;
  for (int i = 0; i < 6; ++i) {
    scans.push_back(test::roomScan({0.3f - 0.15f * float(i), -0.2f + 0.1f * float(i % 2), 1.2f}, 3.0f, 2.5f, 2.0f, 120, 45));
  }
  for (const bool discretize : {false, true}) {
    OccupancyOptions options;
    options.resolution = 0.05;
    OccupancyOctree ours({options, discretize});
    octomap::OcTree reference(options.resolution);
    for (const Scan& scan : scans) {
      ours.insertScan(scan);
      ours.toMaxLikelihood();
      reference.insertPointCloud(test::toOctomapCloud(scan), test::octomapOrigin(scan), -1.0, /*lazy_eval=*/false, discretize);
      reference.toMaxLikelihood();
      reference.prune();
    }
    const auto a = leaves(ours.octree()), b = leaves(reference);
    ASSERT_GT(b.size(), 100u);
    EXPECT_TRUE(a == b) << "discretize " << discretize;
    EXPECT_EQ(ours.octree().size(), reference.size());
    // The compression changed the tree: the same scans without it keep values between the bounds.
    OccupancyOctree plain({options, discretize});
    for (const Scan& scan : scans) plain.insertScan(scan);
    EXPECT_NE(leaves(plain.octree()), a);
  }
}

// graph2tree -simple: OctoMap's insertPointCloudRays, every ray's updates on their own.
TEST(OctreeParity, RayByRayIsInsertPointCloudRays) {
  std::vector<Scan> scans = roomScans();
  Scan outside = scans[0];
  outside.points.push_back({4000.0f, 0.0f, 0.0f});  // beyond the ±32768 keys of 0.1 m
  scans.push_back(outside);
  OccupancyOptions options;
  options.resolution = 0.1;
  OccupancyOctree ours({options});
  octomap::OcTree reference(options.resolution);
  InsertStats stats;
  for (const Scan& scan : scans) {
    ours.insertScanRayByRay(scan, &stats);
    // The last scan is the first with a point outside the keys, which OctoMap would only report.
    reference.insertPointCloudRays(test::toOctomapCloud(&scan == &scans.back() ? scans[0] : scan), test::octomapOrigin(scan));
  }
  const auto a = leaves(ours.octree()), b = leaves(reference);
  ASSERT_GT(b.size(), 100u);
  EXPECT_TRUE(a == b);
  EXPECT_EQ(ours.octree().size(), reference.size());
  EXPECT_EQ(stats.out_of_bounds, 1u);
  EXPECT_EQ(stats.occupied_updates, stats.points - 1);
  EXPECT_GT(stats.free_updates, 10 * stats.occupied_updates) << "every ray's voxels count, shared or not";
  // Not the set-based insertion: voxels crossed by many rays took many misses.
  OccupancyOctree set_based({options});
  for (const Scan& scan : scans) set_based.insertScan(scan);
  EXPECT_NE(leaves(set_based.octree()), a);
  // What OctoMap's method cannot do is refused, not ignored.
  OccupancyOptions cut = options;
  cut.max_range_m = 2.0;
  EXPECT_THROW(OccupancyOctree({cut}).insertScanRayByRay(scans[0]), std::invalid_argument);
  EXPECT_THROW(OccupancyOctree({options, true}).insertScanRayByRay(scans[0]), std::invalid_argument);
  Scan no_return = scans[0];
  no_return.free_ends.push_back({1.0f, 1.0f, 1.0f});
  EXPECT_THROW(OccupancyOctree({options}).insertScanRayByRay(no_return), std::invalid_argument);
}
