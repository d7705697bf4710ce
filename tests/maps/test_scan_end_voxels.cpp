// Scan::end_voxels, the distinct ray ends found where a scan is built: a VoxelMap given them
// must make the same voxels and statistics as when it finds them itself, whatever chunks the
// points were added in, with max-range cuts, free rays and points outside the addressable
// range; and it must not use ends found for another grid, origin or set of points.
#include <InsertStatsAsserts.h>
#include <SyntheticScenes.h>
#include <rangemap/maps/VoxelMap.h>

#include <gtest/gtest.h>

#include <map>

using namespace rangemap;

namespace {

using Contents = std::map<std::tuple<int, int, int>, std::pair<float, std::uint16_t>>;

Contents contents(const VoxelMap& m) {
  Contents out;
  m.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) { out[{i.x(), i.y(), i.z()}] = {v.log_odds, v.hit_count}; });
  return out;
}

VoxelMapOptions options(double resolution, double max_range, int threads) {
  VoxelMapOptions o;
  o.occupancy.resolution = resolution;
  o.occupancy.max_range_m = max_range;
  o.threads = threads;
  return o;
}

/// A room scan with rays of 2.5-5 m, far points, points outside the addressable range and free rays.
Scan testScan() {
  Scan scan = test::roomScan({0.31f, -0.23f, 1.27f}, 4.97f, 3.97f, 2.97f, 160, 60);
  for (int i = 0; i < 40; ++i) scan.points.emplace_back(9.0f + 0.1f * float(i), -0.2f, 1.0f + 0.05f * float(i));
  scan.points.emplace_back(1e7f, 0.0f, 0.0f);
  scan.points.emplace_back(0.0f, -1e7f, 0.0f);
  for (int i = 0; i < 30; ++i) scan.free_ends.emplace_back(-2.0f + 0.2f * float(i), 3.5f, 2.0f);
  scan.free_ends.emplace_back(0.0f, 0.0f, 3e7f);
  return scan;
}

/// The scan's ends found on `grid`, its points added in uneven chunks.
void findEnds(Scan& scan, const EndVoxelGrid& grid) {
  scan.end_voxels.start(grid, scan.origin);
  std::size_t at = 0;
  for (std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{1000}, std::size_t{0}, std::size_t{4096}}) {
    chunk = std::min(chunk, scan.size() - at);
    scan.end_voxels.add(scan.points.data() + at, chunk);
    at += chunk;
  }
  scan.end_voxels.add(scan.points.data() + at, scan.size() - at);
  scan.end_voxels.finish(scan);
}

}  // namespace

TEST(ScanEndVoxels, FoundEndsGiveTheMapsOwnUpdates) {
  for (const double max_range : {-1.0, 3.0}) {
    for (const int threads : {1, 2}) {
      SCOPED_TRACE("max range " + std::to_string(max_range) + ", threads " + std::to_string(threads));
      const Scan plain = testScan();
      Scan found = plain;
      findEnds(found, {0.05, max_range});
      ASSERT_TRUE(found.end_voxels.foundFor(found, {0.05, max_range}));
      EXPECT_GT(found.end_voxels.hitCount(), 1000u);
      EXPECT_EQ(found.end_voxels.outOfBounds(), 3u);  // two points, one free end
      EXPECT_EQ(found.end_voxels.clipped() > 40, max_range > 0);
      VoxelMap a(options(0.05, max_range, threads)), b(options(0.05, max_range, threads));
      InsertStats sa, sb;
      a.insertScan(plain, &sa);
      b.insertScan(found, &sb);
      EXPECT_EQ(contents(a), contents(b));
      test::expectSameInsertStats(sa, sb);
    }
  }
}

// Ends found for a coarser grid, another max range, another origin, or before a point was added
// would put the rays elsewhere: the map finds its own.
TEST(ScanEndVoxels, EndsFoundForAnotherScanOrGridAreNotUsed) {
  const Scan plain = testScan();
  VoxelMap reference(options(0.05, 3.0, 2));
  InsertStats reference_stats;
  reference.insertScan(plain, &reference_stats);
  const auto expectReference = [&](const Scan& scan) {
    VoxelMap m(options(0.05, 3.0, 2));
    InsertStats stats;
    m.insertScan(scan, &stats);
    EXPECT_EQ(contents(m), contents(reference));
    test::expectSameInsertStats(stats, reference_stats);
  };
  for (const EndVoxelGrid& other : {EndVoxelGrid{0.1, 3.0}, EndVoxelGrid{0.05, -1.0}}) {
    Scan scan = plain;
    findEnds(scan, other);
    EXPECT_FALSE(scan.end_voxels.foundFor(scan, {0.05, 3.0}));
    expectReference(scan);
  }
  Scan moved = plain;
  moved.origin += Eigen::Vector3f(0.5f, 0.0f, 0.0f);
  findEnds(moved, {0.05, 3.0});
  moved.origin = plain.origin;
  expectReference(moved);
  Scan grown = plain;
  grown.points.pop_back();
  findEnds(grown, {0.05, 3.0});
  grown.points.push_back(plain.points.back());
  EXPECT_FALSE(grown.end_voxels.foundFor(grown, {0.05, 3.0}));
  expectReference(grown);
  Scan unfinished = plain;
  unfinished.end_voxels.start({0.05, 3.0}, unfinished.origin);
  unfinished.end_voxels.add(unfinished.points.data(), unfinished.size());
  EXPECT_FALSE(unfinished.end_voxels.foundFor(unfinished, {0.05, 3.0}));
  expectReference(unfinished);
  Scan cleared = plain;
  findEnds(cleared, {0.05, 3.0});
  cleared.clear();
  EXPECT_FALSE(cleared.end_voxels.foundFor(cleared, {0.05, 3.0}));
}

// A box too large for bits (2^24 blocks of 8 voxels: points 200 m apart at 5 cm): nothing is found, and the map sorts the rays
// itself as it always did.
TEST(ScanEndVoxels, BoxesTooLargeForBitsAreLeftToTheMap) {
  Scan scan = testScan();
  scan.points.emplace_back(-60.0f, -60.0f, -60.0f);
  scan.points.emplace_back(60.0f, 60.0f, 60.0f);
  Scan found = scan;
  findEnds(found, {0.05, -1.0});
  EXPECT_FALSE(found.end_voxels.foundFor(found, {0.05, -1.0}));
  VoxelMap a(options(0.05, -1.0, 2)), b(options(0.05, -1.0, 2));
  InsertStats sa, sb;
  a.insertScan(scan, &sa);
  b.insertScan(found, &sb);
  EXPECT_EQ(contents(a), contents(b));
  test::expectSameInsertStats(sa, sb);
}
