#include <TumFrames.h>
#include <rangemap/integration/BatchInsert.h>
#include <rangemap/integration/LiveMap.h>
#include <rangemap/maps/ColourOctree.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/VoxelMap.h>

#include <gtest/gtest.h>

#include <atomic>
#include <bit>
#include <map>
#include <memory>
#include <thread>
#include <tuple>
#include <vector>

// Maps queried while they grow (LiveMap) and VoxelMap's copy-on-write snapshots. The concurrent
// tests also run under ThreadSanitizer (scripts/test.sh).

using namespace rangemap;

namespace {

test::TumScanSet scanSet() {
  test::TumScanSet set;
  set.frames = 6;
  set.stride = 3;  // ~30 k points a frame: quick under ThreadSanitizer, still real structure
  return set;
}

/// Gives each point a colour from its position, so colour fusion has something to fuse.
std::vector<Scan> colouredScans() {
  std::vector<Scan> scans = test::tumScans(scanSet());
  for (Scan& scan : scans) {
    scan.colours.clear();
    for (const Eigen::Vector3f& p : scan.points) {
      scan.colours.push_back(RGB8{std::uint8_t(int(p.x() * 100) & 255), std::uint8_t(int(p.y() * 100) & 255),
                                  std::uint8_t(int(p.z() * 100) & 255)});
    }
  }
  return scans;
}

VoxelMapOptions voxelOptions(bool colour = false) {
  VoxelMapOptions o;
  o.occupancy.resolution = 0.05;
  o.colour = colour;
  o.threads = 1;  // TBB's workers are not instrumented: ThreadSanitizer would see their hand-offs as races
  return o;
}

OctreeOptions octreeOptions() {
  OctreeOptions o;
  o.occupancy.resolution = 0.05;
  o.threads = 1;
  return o;
}

using VoxelDump = std::map<std::tuple<int, int, int>, std::tuple<float, int, int>>;

VoxelDump dump(const VoxelMap& map) {
  VoxelDump out;
  map.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) {
    const auto colour = map.colourOf(i);
    const int rgb = colour ? colour->r | colour->g << 8 | colour->b << 16 : -1;
    out[{i.x(), i.y(), i.z()}] = {v.log_odds, v.hit_count, rgb};
  });
  return out;
}

/// An order-independent digest of every known voxel (or leaf) and its value.
std::uint64_t digest(const VoxelMap& map) {
  std::uint64_t sum = 0;
  map.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) {
    const std::uint64_t key = std::uint64_t(std::uint32_t(i.x())) * 0x9E3779B97F4A7C15ull ^
                              std::uint64_t(std::uint32_t(i.y())) * 0xC2B2AE3D27D4EB4Full ^ std::uint64_t(std::uint32_t(i.z()));
    sum += (key ^ std::bit_cast<std::uint32_t>(v.log_odds)) * 0xFF51AFD7ED558CCDull + v.hit_count;
  });
  return sum;
}

std::uint64_t digest(const OccupancyOctree& map) {
  std::uint64_t sum = 0;
  for (auto it = map.octree().begin_leafs(), end = map.octree().end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey k = it.getKey();
    const std::uint64_t key = (std::uint64_t(k[0]) << 40 | std::uint64_t(k[1]) << 20 | k[2]) * 31 + it.getDepth();
    sum += (key ^ std::bit_cast<std::uint32_t>(it->getLogOdds())) * 0xFF51AFD7ED558CCDull;
  }
  return sum;
}

/// digests[k]: the map after the first k scans, built on one thread with no reader around.
template <class Map, class Options>
std::vector<std::uint64_t> digestsOfSequentialBuild(const Options& options, const std::vector<Scan>& scans) {
  Map map(options);
  std::vector<std::uint64_t> digests{digest(map)};
  for (const Scan& scan : scans) {
    map.insertScan(scan);
    digests.push_back(digest(map));
  }
  return digests;
}

struct Seen {
  std::uint64_t updates;
  std::uint64_t digest;
};

/// One thread inserts the scans into a LiveMap while two query it in a loop: every view must be
/// the map after a whole number of scans, exactly. The writer waits for both readers to have
/// seen each version, so every version is checked and readers run during every insertion.
template <class Map, class Options>
void checkReadersSeeWholeScans(const Options& options) {
  const std::vector<Scan> scans = test::tumScans(scanSet());
  const std::vector<std::uint64_t> expected = digestsOfSequentialBuild<Map>(options, scans);
  LiveMap<Map> live(options);
  std::atomic<bool> done{false};
  std::array<std::atomic<std::uint64_t>, 2> newest_seen{};
  std::array<std::vector<Seen>, 2> seen;
  auto reader = [&](int r) {
    while (!done.load()) {
      const typename LiveMap<Map>::View view = live.read();
      seen[r].push_back({view.updates(), digest(*view)});
      // The other queries, to run beside the insertion (their answers depend on the version).
      (void)view->castRay(Eigen::Vector3d(1.3, 0.6, 1.5), Eigen::Vector3d(0.1, 0.2, 1.0), 5.0);
      (void)view->occupancyAt(Eigen::Vector3d(1.3, 0.6, 2.5));
      std::size_t occupied = 0;
      view->forEachOccupiedInBox(Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3, 3, 3)),
                                 [&](const OccupiedCell&) { ++occupied; });
      newest_seen[r].store(view.updates());
    }
  };
  std::thread r0(reader, 0), r1(reader, 1);
  for (std::uint64_t k = 0; k < scans.size(); ++k) {
    while (newest_seen[0].load() < k || newest_seen[1].load() < k) std::this_thread::yield();
    live.insertScan(scans[k]);
  }
  while (newest_seen[0].load() < scans.size() || newest_seen[1].load() < scans.size()) std::this_thread::yield();
  done = true;
  r0.join();
  r1.join();
  for (const auto& list : seen) {
    ASSERT_FALSE(list.empty());
    for (const Seen& s : list) {
      ASSERT_LE(s.updates, scans.size());
      EXPECT_EQ(s.digest, expected[s.updates]) << "a view of the map after " << s.updates << " scans";
    }
  }
  EXPECT_EQ(digest(*live.read()), expected.back());
  EXPECT_EQ(live.read().updates(), scans.size());
}

}  // namespace

TEST(VoxelMapSnapshot, StaysAsItWasWhileTheMapGoesOn) {
  const std::vector<Scan> scans = colouredScans();
  VoxelMap map(voxelOptions(true)), first_half(voxelOptions(true)), all(voxelOptions(true));
  for (std::size_t k = 0; k < scans.size(); ++k) {
    if (k < 3) {
      map.insertScan(scans[k]);
      first_half.insertScan(scans[k]);
    }
    all.insertScan(scans[k]);
  }
  const VoxelMap snapshot = map.snapshot();
  EXPECT_EQ(dump(snapshot), dump(first_half));
  for (std::size_t k = 3; k < scans.size(); ++k) map.insertScan(scans[k]);
  EXPECT_EQ(dump(snapshot), dump(first_half)) << "the snapshot changed with its map";
  EXPECT_EQ(dump(map), dump(all)) << "the map after a snapshot differs from one never snapshotted";
  EXPECT_EQ(snapshot.knownBox().lo, first_half.knownBox().lo);
  EXPECT_EQ(snapshot.knownBox().hi, first_half.knownBox().hi);
  EXPECT_GT(dump(all).size(), dump(first_half).size());
  std::size_t coloured = 0;
  for (const auto& [key, value] : dump(all)) coloured += std::get<2>(value) >= 0;
  EXPECT_GT(coloured, 1000u) << "the colour arrays are copied on write too";
}

TEST(VoxelMapSnapshot, ASnapshotChangedLeavesItsMapAlone) {
  const std::vector<Scan> scans = colouredScans();
  VoxelMap map(voxelOptions(true)), reference(voxelOptions(true));
  map.insertScan(scans[0]);
  reference.insertScan(scans[0]);
  VoxelMap copy = map.snapshot();
  VoxelMap copy_of_copy = copy.snapshot();
  copy.insertScan(scans[1]);
  EXPECT_EQ(dump(map), dump(reference));
  EXPECT_EQ(dump(copy_of_copy), dump(reference));
  reference.insertScan(scans[1]);
  EXPECT_EQ(dump(copy), dump(reference));
}

TEST(VoxelMapSnapshot, ManySnapshotsEachKeepTheirScans) {
  const std::vector<Scan> scans = test::tumScans(scanSet());
  const std::vector<std::uint64_t> expected = digestsOfSequentialBuild<VoxelMap>(voxelOptions(), scans);
  VoxelMap map(voxelOptions());
  std::vector<VoxelMap> snapshots;
  snapshots.push_back(map.snapshot());
  for (const Scan& scan : scans) {
    map.insertScan(scan);
    snapshots.push_back(map.snapshot());
  }
  for (std::size_t k = 0; k < snapshots.size(); ++k) EXPECT_EQ(digest(snapshots[k]), expected[k]) << k;
}

TEST(VoxelMapSnapshot, OutlivesItsMapAndDiesOnAnotherThread) {
  // A snapshot's blocks live in its map's block pool: the pool must stay while they do.
  const std::vector<Scan> scans = colouredScans();
  auto map = std::make_unique<VoxelMap>(voxelOptions(true));
  map->insertScan(scans[0]);
  VoxelMap snapshot = map->snapshot();
  const auto expected = dump(*map);
  map->insertScan(scans[1]);  // copies the blocks it writes, from the same pool
  map.reset();
  EXPECT_EQ(dump(snapshot), expected);
  snapshot.insertScan(scans[1]);  // goes on from the blocks of a map that is gone
  std::thread([kept = std::move(snapshot)]() mutable { kept = VoxelMap(voxelOptions(true)); }).join();
}

TEST(LiveMap, VoxelMapReadersSeeWholeScans) { checkReadersSeeWholeScans<VoxelMap>(voxelOptions()); }

TEST(LiveMap, OctreeReadersSeeWholeScans) { checkReadersSeeWholeScans<OccupancyOctree>(octreeOptions()); }

TEST(LiveMap, AVoxelMapViewKeptOpenStaysTheSame) {
  const std::vector<Scan> scans = test::tumScans(scanSet());
  const std::vector<std::uint64_t> expected = digestsOfSequentialBuild<VoxelMap>(voxelOptions(), scans);
  LiveMap<VoxelMap> live(voxelOptions());
  live.insertScan(scans[0]);
  const LiveMap<VoxelMap>::View kept = live.read();
  std::thread writer([&] {
    for (std::size_t k = 1; k < scans.size(); ++k) live.insertScan(scans[k]);
  });
  const std::uint64_t while_writing = digest(*kept);
  writer.join();
  EXPECT_EQ(kept.updates(), 1u);
  EXPECT_EQ(while_writing, expected[1]);
  EXPECT_EQ(digest(*kept), expected[1]);
  EXPECT_EQ(digest(*live.read()), expected.back());
}

TEST(LiveMap, TakesObservationsAsAMapDoes) {
  // insertObservationInto and insertObservations go through LiveMap as through the map itself.
  std::vector<std::shared_ptr<const Observation3DRangeScan>> observations;
  std::vector<Pose3D> poses;
  for (int i = 0; i < 3; ++i) {
    observations.push_back(std::make_shared<const Observation3DRangeScan>(test::tumDepthObservation(i)));
    poses.emplace_back(1.3 + 0.01 * i, 0.6, 1.5, 0.05 * i, 0.3, 0.02 * i);
  }
  VoxelMapOptions projective = voxelOptions();
  projective.insertion = VoxelInsertion::projective;
  for (const VoxelMapOptions& options : {voxelOptions(), projective}) {
    VoxelMap plain(options);
    LiveMap<VoxelMap> live(options), batched(options);
    for (std::size_t i = 0; i < observations.size(); ++i) {
      insertObservationInto(plain, *observations[i], &poses[i]);
      insertObservationInto(live, *observations[i], &poses[i]);
    }
    BatchInsertOptions batch;
    batch.threads = 1;
    insertObservations(batched, std::span(observations), std::span(poses), batch);
    EXPECT_EQ(dump(*live.read()), dump(plain));
    EXPECT_EQ(dump(*batched.read()), dump(plain));
    EXPECT_EQ(live.read().updates(), 3u);
    EXPECT_EQ(batched.read().updates(), 3u) << "a batch publishes after every scan";
  }
  OccupancyOctree plain(octreeOptions());
  LiveMap<OccupancyOctree> live(octreeOptions());
  for (std::size_t i = 0; i < observations.size(); ++i) {
    insertObservationInto(plain, *observations[i], &poses[i]);
    insertObservationInto(live, *observations[i], &poses[i]);
  }
  EXPECT_EQ(digest(*live.read()), digest(plain));
}

TEST(LiveMap, UpdateRunsAnyChangeAsOneVersion) {
  const std::vector<Scan> scans = test::tumScans(scanSet());
  LiveMap<ColourOctree> live(octreeOptions());
  const bool changed = live.update([&](ColourOctree& map) {
    bool any = false;
    for (const Scan& scan : scans) any = map.insertScan(scan) || any;
    return any;
  });
  EXPECT_TRUE(changed);
  EXPECT_EQ(live.read().updates(), 1u);
  EXPECT_GT(live.read()->octree().getNumLeafNodes(), 1000u);
}
