// ThreadBits, where the walkers of one scan on several threads mark its free voxels: each thread
// marks either the shared set (the first one alone, or all of them with atomic ORs when copies
// would cost more) or a copy of its own; and FreeVoxelMarks, where the OctoMap walkers also keep
// raster-order bits of their own (ThreadLinearBits). Built and run under ThreadSanitizer (label
// "concurrent"): the walkers run on std::threads here and the copies are united with oneTBB held
// to the calling thread, so that every access TSan sees is one of the test's threads', not
// oneTBB's uninstrumented hand-offs. A thread given the shared set "exclusively" while another
// writes it would show as a race; a lost mark, a copy left out of the union or a block allocated
// twice, as a set unlike the one a single walker marks.
#include "RayKernels.h"
#include "ThreadBits.h"

#include <rangemap/core/VoxelIndex.h>
#include <rangemap/maps/OctoMapRays.h>
#include <rangemap/maps/VoxelWalk.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <thread>
#include <tuple>
#include <vector>

using namespace rangemap;
using namespace rangemap::detail;

namespace {

constexpr double kResolution = 0.1;
constexpr int kWalkers = 3;

using VoxelList = std::vector<std::tuple<int, int, int>>;

/// Rays from one origin to a shell of end points `radius` voxels away, in a spiral of directions.
std::vector<VoxelWalk> shellWalks(int rays, double radius) {
  const Eigen::Vector3d origin(0.013, 0.021, 0.034);
  VoxelIndex origin_index = VoxelIndex::Zero();
  if (!voxelIndexOf(origin, 1.0 / kResolution, origin_index)) return {};
  std::vector<VoxelWalk> walks;
  for (int i = 0; i < rays; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / rays, r = std::sqrt(1.0 - z * z), phi = 2.399963 * i;
    const Eigen::Vector3d end =
        origin + radius * kResolution * Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
    VoxelIndex end_index = VoxelIndex::Zero();
    if (!voxelIndexOf(end, 1.0 / kResolution, end_index)) continue;
    walks.push_back(startVoxelWalk(origin, end, kResolution, origin_index, end_index));
  }
  return walks;
}

VoxelList voxelsOf(const BlockBitSet& set) {
  VoxelList out;
  set.forEach([&](const Eigen::Vector3i& v) { out.emplace_back(v.x(), v.y(), v.z()); });
  std::sort(out.begin(), out.end());
  return out;
}

struct Marked {
  VoxelList inside, outside;
};

/// What one walker marks with the whole scan to itself: the reference.
Marked markedByOneWalker(const std::vector<VoxelWalk>& walks, const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) {
  BlockBitSet set(lo, hi);
  Marked m;
  const std::function<void(const VoxelIndex&)> outside = [&](const VoxelIndex& v) {
    m.outside.emplace_back(v.x(), v.y(), v.z());
  };
  markVoxelWalks(walks.data(), walks.size(), &set, outside, BitSetSharing::exclusive);
  m.inside = voxelsOf(set);
  std::sort(m.outside.begin(), m.outside.end());
  return m;
}

/// Runs mark(begin, count, outside) over interleaved batches of 64 of n walks, as the pipeline's
/// tasks take them, on kWalkers std::threads (and `alongside`, if any, on one more); then unites
/// `marks` with oneTBB held to this thread. Returns what the walkers handed to `outside`, sorted.
template <class Marks, class MarkBatch>
VoxelList walkOnThreads(std::size_t n, Marks& marks, const MarkBatch& mark,
                        const std::function<void()>& alongside = {}) {
  std::vector<VoxelList> outside(kWalkers);
  std::vector<std::thread> threads;
  for (int t = 0; t < kWalkers; ++t) {
    threads.emplace_back([&, t] {
      for (std::size_t b = std::size_t(t) * 64; b < n; b += kWalkers * 64)
        mark(b, std::min<std::size_t>(64, n - b), outside[t]);
    });
  }
  if (alongside) threads.emplace_back(alongside);
  for (std::thread& t : threads) t.join();
  {
    const tbb::global_control on_this_thread(tbb::global_control::max_allowed_parallelism, 1);
    marks.unite();
  }
  VoxelList all;
  for (const VoxelList& list : outside) all.insert(all.end(), list.begin(), list.end());
  std::sort(all.begin(), all.end());
  return all;
}

/// The same walks split among kWalkers std::threads marking through one ThreadBits, while
/// `alongside` (if any) runs on another thread.
Marked markedByWalkers(const std::vector<VoxelWalk>& walks, const Eigen::Vector3i& lo, const Eigen::Vector3i& hi,
                       bool others_write_shared, const std::function<void(BlockBitSet&)>& alongside = {}) {
  BlockBitSet shared(lo, hi);
  ThreadBits marks(&shared, kWalkers, others_write_shared);
  const auto mark = [&](std::size_t begin, std::size_t count, VoxelList& outside) {
    const std::function<void(const VoxelIndex&)> to_list = [&](const VoxelIndex& v) {
      outside.emplace_back(v.x(), v.y(), v.z());
    };
    markVoxelWalks(walks.data() + begin, count, marks.local(), to_list, marks.sharing());
  };
  VoxelList outside =
      walkOnThreads(walks.size(), marks, mark, alongside ? std::function<void()>([&] { alongside(shared); }) : nullptr);
  return {voxelsOf(shared), std::move(outside)};
}

}  // namespace

TEST(ThreadBitsConcurrent, ADenseBoxMarkedByThreeWalkersWithCopiesIsTheOneWalkersSet) {
  // A camera-sized box, smaller than the rays' reach: copies per thread, and voxels outside.
  const Eigen::Vector3i lo(-24, -24, -16), hi(24, 24, 16);
  ASSERT_TRUE(BlockBitSet(lo, hi).dense());
  const auto walks = shellWalks(6000, 30.0);
  const Marked one = markedByOneWalker(walks, lo, hi);
  const Marked many = markedByWalkers(walks, lo, hi, false);
  EXPECT_GT(one.inside.size(), 5000u);
  EXPECT_GT(one.outside.size(), 1000u);
  EXPECT_EQ(many.inside, one.inside);
  EXPECT_EQ(many.outside, one.outside);
}

TEST(ThreadBitsConcurrent, WhileAnotherThreadSetsBitsInTheSharedSetEveryWalkerMarksACopy) {
  // As uncertain rays do (traceRays): bits set in the shared set itself, with atomic ORs, while
  // the walkers run; no walker may then have the shared set to itself.
  const Eigen::Vector3i lo(-24, -24, -16), hi(24, 24, 16);
  const auto walks = shellWalks(6000, 30.0);
  const Marked one = markedByOneWalker(walks, lo, hi);
  VoxelList planes;
  const auto set_planes = [&](BlockBitSet& shared) {
    for (int x = lo.x(); x <= hi.x(); ++x) {
      for (int y = lo.y(); y <= hi.y(); ++y) shared.insert(Eigen::Vector3i(x, y, hi.z()));
    }
  };
  for (int x = lo.x(); x <= hi.x(); ++x) {
    for (int y = lo.y(); y <= hi.y(); ++y) planes.emplace_back(x, y, hi.z());
  }
  VoxelList expected = one.inside;
  expected.insert(expected.end(), planes.begin(), planes.end());
  std::sort(expected.begin(), expected.end());
  expected.erase(std::unique(expected.begin(), expected.end()), expected.end());
  const Marked many = markedByWalkers(walks, lo, hi, true, set_planes);
  EXPECT_EQ(many.inside, expected);
  EXPECT_EQ(many.outside, one.outside);
}

TEST(ThreadBitsConcurrent, ASparseBoxTooLargeForCopiesIsMarkedSharedWithBlocksAllocatedOnce) {
  // A LiDAR-sized box above kMaxOwnSparseBlocks: every walker marks the shared sparse set, whose
  // blocks the first insertion into them allocates, from whichever thread gets there first.
  const Eigen::Vector3i lo(-700, -700, -700), hi(700, 700, 700);
  const BlockBitSet probe(lo, hi);
  ASSERT_FALSE(probe.dense());
  ASSERT_GT(probe.blockCount(), ThreadBits::kMaxOwnSparseBlocks);
  const auto walks = shellWalks(6000, 60.0);
  const Marked one = markedByOneWalker(walks, lo, hi);
  const Marked many = markedByWalkers(walks, lo, hi, false);
  EXPECT_GT(one.inside.size(), 20000u);
  EXPECT_TRUE(one.outside.empty());
  EXPECT_EQ(many.inside, one.inside);
  EXPECT_TRUE(many.outside.empty());
}

TEST(ThreadBitsConcurrent, OctoMapWalksOnThreeThreadsMarkTheKeysOneWalkerMarks) {
  // The OctoMap-exact walker's marks (FreeVoxelMarks): on a camera-sized dense box, the shared
  // set with atomic ORs beside each thread's raster-order bits where the vector walker runs.
  const OctoMapKeying keying(kResolution);
  const octomap::point3d origin(0.013f, 0.021f, 0.034f);
  octomap::OcTreeKey o;
  ASSERT_TRUE(keying.coordToKeyChecked(origin, o));
  const Eigen::Vector3i lo(o[0] - 24, o[1] - 24, o[2] - 16), hi(o[0] + 24, o[1] + 24, o[2] + 16);
  std::vector<OctoMapKeying::RayWalk> walks;
  for (const VoxelWalk& w : shellWalks(6000, 30.0)) {
    const Eigen::Vector3d end = (w.end.cast<double>() + Eigen::Vector3d::Constant(0.5)) * kResolution;
    OctoMapKeying::RayWalk walk;
    if (keying.startRay(origin, octomap::point3d(float(end.x()), float(end.y()), float(end.z())), walk))
      walks.push_back(walk);
  }
  const auto to = [](VoxelList& list) {
    return [&list](const octomap::OcTreeKey& k) { list.emplace_back(k[0], k[1], k[2]); };
  };
  BlockBitSet single(lo, hi);
  VoxelList single_outside;
  markRayKeys(walks.data(), walks.size(), &single, to(single_outside), BitSetSharing::exclusive);
  std::sort(single_outside.begin(), single_outside.end());

  BlockBitSet shared(lo, hi);
  FreeVoxelMarks marks(&shared, kWalkers);
  const auto mark = [&](std::size_t begin, std::size_t count, VoxelList& outside) {
    const FreeVoxelMarks::Local mine = marks.local();
    markRayKeys(walks.data() + begin, count, mine.free, to(outside), mine.sharing, mine.linear);
  };
  const VoxelList all_outside = walkOnThreads(walks.size(), marks, mark);
  EXPECT_GT(single.count(), 5000u);
  EXPECT_GT(single_outside.size(), 1000u);
  EXPECT_EQ(voxelsOf(shared), voxelsOf(single));
  EXPECT_EQ(all_outside, single_outside);
}
