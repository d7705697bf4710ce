// VoxelMap::castScan and insertScan(scan, cast), the two halves of insertScan the batch pipeline
// runs on different threads: applying a cast must give insertScan's map and statistics for every
// kind of scan (found end voxels or not, range-uncertainty bands, colours, an origin outside the
// map's keys), casts made before any insertion must give the sequential map (casting reads no
// voxel), a map of the same options applies another's cast as its own, and a cast made with
// other options is refused.
#include <InsertStatsAsserts.h>
#include <SyntheticScenes.h>
#include <rangemap/maps/VoxelMap.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

using namespace rangemap;

namespace {

using CastContents = std::map<std::tuple<int, int, int>, std::tuple<float, std::uint16_t, std::uint32_t>>;

CastContents castContents(const VoxelMap& m) {
  CastContents out;
  m.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) {
    const std::optional<RGB8> c = m.colourOf(i);
    const std::uint32_t rgb = c ? (std::uint32_t(c->r) << 16 | std::uint32_t(c->g) << 8 | c->b) | 1u << 24 : 0;
    out[{i.x(), i.y(), i.z()}] = {v.log_odds, v.hit_count, rgb};
  });
  return out;
}

struct CastCase {
  std::string name;
  VoxelMapOptions options;
  std::vector<Scan> scans;
};

Scan withCastEndsFound(Scan scan, const VoxelMap& map) {
  const std::optional<EndVoxelGrid> grid = map.endVoxelGrid();
  scan.end_voxels.start(*grid, scan.origin, scan.size());
  scan.end_voxels.add(scan.points.data(), scan.size());
  scan.end_voxels.finish(scan);
  EXPECT_TRUE(scan.end_voxels.foundFor(scan, *grid));
  return scan;
}

/// Three room scans from different places (overlapping, so updates pile up), with far points
/// cut at max range, a point outside the addressable range and free rays.
std::vector<Scan> castTestScans() {
  std::vector<Scan> scans;
  for (const Eigen::Vector3f& origin :
       {Eigen::Vector3f(0.31f, -0.23f, 1.27f), Eigen::Vector3f(-1.1f, 0.8f, 1.6f), Eigen::Vector3f(0.9f, 0.2f, 0.7f)}) {
    Scan scan = test::roomScan(origin, 4.97f, 3.97f, 2.97f, 120, 50);
    scan.points.emplace_back(1e7f, 0.0f, 0.0f);
    for (int i = 0; i < 20; ++i) scan.free_ends.emplace_back(-2.0f + 0.2f * float(i), 3.5f, 2.0f);
    scans.push_back(std::move(scan));
  }
  return scans;
}

std::vector<CastCase> castCases() {
  std::vector<CastCase> out;
  for (const int threads : {1, 2}) {
    const std::string on = " on " + std::to_string(threads) + " threads";
    VoxelMapOptions plain;
    plain.occupancy.resolution = 0.05;
    plain.occupancy.max_range_m = 3.5;
    plain.threads = threads;
    out.push_back({"rays found by the map" + on, plain, castTestScans()});

    CastCase found{"end voxels found where the scans were built" + on, plain, {}};
    const VoxelMap grid_of(plain);
    for (const Scan& s : castTestScans()) found.scans.push_back(withCastEndsFound(s, grid_of));
    out.push_back(found);

    VoxelMapOptions exact = plain;
    exact.discretize = false;
    out.push_back({"every point its own ray" + on, exact, castTestScans()});

    VoxelMapOptions banded = plain;
    banded.occupancy.sensor_model = SensorModel::range_uncertainty;
    CastCase bands{"range-uncertainty bands" + on, banded, castTestScans()};
    for (Scan& s : bands.scans) s.sigmas.assign(s.size(), 0.04f);
    out.push_back(bands);

    VoxelMapOptions coloured = plain;
    coloured.colour = true;
    CastCase colours{"colours" + on, coloured, castTestScans()};
    for (Scan& s : colours.scans) {
      for (std::size_t i = 0; i < s.size(); ++i) s.colours.push_back({std::uint8_t(i), std::uint8_t(3 * i), 200});
    }
    out.push_back(colours);

    CastCase outside{"an origin outside the map's keys" + on, plain, castTestScans()};
    outside.scans[1].origin = Eigen::Vector3f(0.0f, 4e6f, 0.0f);
    out.push_back(outside);
  }
  return out;
}

}  // namespace

TEST(CastScan, InsertingTheCastGivesInsertScansMapAndStatistics) {
  for (const CastCase& c : castCases()) {
    SCOPED_TRACE(c.name);
    VoxelMap whole(c.options), halves(c.options);
    for (const Scan& scan : c.scans) {
      InsertStats a, b;
      const bool changed_a = whole.insertScan(scan, &a);
      CastScan cast = halves.castScan(scan);
      EXPECT_EQ(cast.stats().points, scan.size());
      const bool changed_b = halves.insertScan(scan, std::move(cast), &b);
      EXPECT_EQ(changed_a, changed_b);
      test::expectSameInsertStats(a, b);
    }
    const CastContents voxels = castContents(halves);
    EXPECT_EQ(castContents(whole), voxels);
    EXPECT_GT(voxels.size(), 10000u);
    const bool coloured =
        std::any_of(voxels.begin(), voxels.end(), [](const auto& v) { return std::get<2>(v.second) != 0; });
    EXPECT_EQ(coloured, c.options.colour);  // the colour case fuses some
  }
}

// What the batch pipeline relies on: a scan's cast does not depend on what the map holds, so
// casts made before the earlier scans were applied give the sequential map.
TEST(CastScan, CastsMadeBeforeAnyInsertionGiveTheSequentialMap) {
  for (const CastCase& c : castCases()) {
    SCOPED_TRACE(c.name);
    VoxelMap sequential(c.options), ahead(c.options);
    std::vector<CastScan> casts;
    for (const Scan& scan : c.scans) casts.push_back(ahead.castScan(scan));
    for (std::size_t i = 0; i < c.scans.size(); ++i) {
      sequential.insertScan(c.scans[i]);
      ahead.insertScan(c.scans[i], std::move(casts[i]));
    }
    EXPECT_EQ(castContents(sequential), castContents(ahead));
  }
}

TEST(CastScan, ACastMadeWithOtherOptionsOrMovedFromIsRefused) {
  VoxelMapOptions o;
  o.occupancy.resolution = 0.1;
  VoxelMap a(o);
  const Scan scan = test::roomScan({0.1f, 0.2f, 1.0f}, 3.0f, 2.0f, 2.5f, 40, 20);
  const auto refused = [&](VoxelMapOptions other) {
    VoxelMap b(other);
    EXPECT_THROW(b.insertScan(scan, a.castScan(scan)), std::invalid_argument);
    EXPECT_EQ(b.knownVoxelCount(), 0u);
  };
  VoxelMapOptions finer = o, ranged = o, undiscretized = o, missing = o;
  finer.occupancy.resolution = 0.05;
  ranged.occupancy.max_range_m = 2.0;
  undiscretized.discretize = false;
  missing.occupancy.prob_miss = 0.45;
  for (const VoxelMapOptions& other : {finer, ranged, undiscretized, missing}) refused(other);
  CastScan taken = a.castScan(scan);
  CastScan keeper = std::move(taken);
  EXPECT_THROW(a.insertScan(scan, std::move(taken)),
               std::invalid_argument);  // NOLINT(bugprone-use-after-move): the point
  EXPECT_TRUE(a.insertScan(scan, std::move(keeper)));
}

// A cast depends on the options and the scan alone: another map of the same options, the
// caster after a move, and a snapshot of it each apply it as their own insertScan would.
TEST(CastScan, AMapWithTheSameOptionsAppliesTheCastAsItsOwn) {
  VoxelMapOptions o;
  o.occupancy.resolution = 0.1;
  o.threads = 1;  // threads change nothing of a cast
  const Scan first = test::roomScan({0.1f, 0.2f, 1.0f}, 3.0f, 2.0f, 2.5f, 40, 20);
  const Scan second = test::roomScan({0.4f, -0.1f, 1.2f}, 3.0f, 2.0f, 2.5f, 40, 20);
  VoxelMap expected(o);
  expected.insertScan(first);
  expected.insertScan(second);
  ASSERT_GT(castContents(expected).size(), 1000u);

  VoxelMapOptions two_threads = o;
  two_threads.threads = 2;
  VoxelMap caster(two_threads), other(o);
  other.insertScan(first, caster.castScan(first));
  other.insertScan(second, caster.castScan(second));
  EXPECT_EQ(castContents(other), castContents(expected));
  EXPECT_EQ(caster.knownVoxelCount(), 0u);

  VoxelMap original(o);
  CastScan early = original.castScan(second);
  original.insertScan(first);
  VoxelMap moved = std::move(original);
  moved.insertScan(second, std::move(early));
  EXPECT_EQ(castContents(moved), castContents(expected));

  VoxelMap growing(o);
  growing.insertScan(first);
  VoxelMap view = growing.snapshot();
  view.insertScan(second, growing.castScan(second));
  EXPECT_EQ(castContents(view), castContents(expected));
}
