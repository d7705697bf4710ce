// VoxelMap::castScan is const and may run while another thread inserts into the same map (the
// batch pipeline casts the next scans on the threads that build them): built and run under
// ThreadSanitizer (label "concurrent"). The maps work on one thread each here (threads = 1), so
// that every access TSan sees is one of the two std::threads', not oneTBB's uninstrumented
// hand-offs.
#include <SyntheticScenes.h>
#include <rangemap/maps/VoxelMap.h>

#include <gtest/gtest.h>

#include <map>
#include <thread>
#include <utility>
#include <vector>

using namespace rangemap;

TEST(CastScanConcurrent, CastingBesideAnInsertionGivesTheSequentialMap) {
  VoxelMapOptions o;
  o.occupancy.resolution = 0.05;
  o.occupancy.max_range_m = 4.0;
  o.threads = 1;
  std::vector<Scan> scans;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3f origin(-1.5f + 0.4f * float(i), 0.3f * float(i % 3) - 0.3f, 1.0f + 0.1f * float(i));
    scans.push_back(test::roomScan(origin, 4.97f, 3.97f, 2.97f, 90, 40));
  }
  VoxelMap sequential(o), overlapped(o);
  for (const Scan& scan : scans) sequential.insertScan(scan);

  const std::size_t half = scans.size() / 2;
  std::vector<CastScan> later;
  std::thread caster([&] {
    for (std::size_t i = half; i < scans.size(); ++i) later.push_back(std::as_const(overlapped).castScan(scans[i]));
  });
  for (std::size_t i = 0; i < half; ++i) overlapped.insertScan(scans[i]);
  caster.join();
  for (std::size_t i = half; i < scans.size(); ++i) overlapped.insertScan(scans[i], std::move(later[i - half]));

  std::map<std::tuple<int, int, int>, std::pair<float, std::uint16_t>> a, b;
  sequential.forEachKnownVoxel([&](const VoxelIndex& v, const Voxel& x) {
    a[{v.x(), v.y(), v.z()}] = {x.log_odds, x.hit_count};
  });
  overlapped.forEachKnownVoxel([&](const VoxelIndex& v, const Voxel& x) {
    b[{v.x(), v.y(), v.z()}] = {x.log_odds, x.hit_count};
  });
  EXPECT_EQ(a, b);
  EXPECT_GT(a.size(), 10000u);
}
