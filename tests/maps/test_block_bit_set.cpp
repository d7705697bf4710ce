// BlockBitSet in both of its layouts: a small box (every block allocated) and a LiDAR-sized box
// (blocks allocated on first insert, by whichever thread gets there first). Both must hold
// exactly the inserted voxels, whatever the number of threads inserting at once.
#include "BlockBitSet.h"
#include "LinearBits.h"

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <thread>
#include <tuple>
#include <vector>

using rangemap::detail::BlockBitSet;
using rangemap::detail::LinearBits;
using VoxelTuple = std::tuple<int, int, int>;

namespace {

std::set<VoxelTuple> contents(const BlockBitSet& bits) {
  std::set<VoxelTuple> out;
  bits.forEach([&](const Eigen::Vector3i& v) { out.emplace(v.x(), v.y(), v.z()); });
  return out;
}

void checkBox(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> x(lo.x(), hi.x()), y(lo.y(), hi.y()), z(lo.z(), hi.z());
  std::vector<Eigen::Vector3i> voxels;
  for (int i = 0; i < 20000; ++i) voxels.emplace_back(x(rng), y(rng), z(rng));
  for (int i = 0; i < 2000; ++i) voxels.push_back(voxels[std::size_t(i) * 3]);  // repeats
  voxels.push_back(lo);
  voxels.push_back(hi);
  std::set<VoxelTuple> expected;
  for (const auto& v : voxels) expected.emplace(v.x(), v.y(), v.z());

  BlockBitSet bits(lo, hi);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (std::size_t i = std::size_t(t); i < voxels.size(); i += 4) bits.insert(voxels[i]);
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(contents(bits), expected);
  EXPECT_EQ(bits.count(), expected.size());
  for (const auto& v : voxels) EXPECT_TRUE(bits.test(v));

  // Subtracting half of the voxels leaves the other half.
  BlockBitSet half(lo, hi);
  std::set<VoxelTuple> rest = expected;
  for (std::size_t i = 0; i < voxels.size(); i += 2) {
    half.insert(voxels[i]);
    rest.erase({voxels[i].x(), voxels[i].y(), voxels[i].z()});
  }
  bits.subtract(half);
  EXPECT_EQ(contents(bits), rest);
}

}  // namespace

TEST(BlockBitSet, SmallBoxHoldsExactlyTheInsertedVoxels) {
  const Eigen::Vector3i lo(-37, -5, 3), hi(60, 41, 90);
  ASSERT_LE(BlockBitSet::volume(lo, hi), BlockBitSet::kMaxDenseVoxels);
  checkBox(lo, hi);
}

TEST(BlockBitSet, LargeBoxAllocatesBlocksOnDemandAndHoldsExactlyTheInsertedVoxels) {
  const Eigen::Vector3i lo(-800, -800, -30), hi(800, 800, 170);  // a KITTI scan at 0.1 m
  ASSERT_GT(BlockBitSet::volume(lo, hi), BlockBitSet::kMaxDenseVoxels);
  ASSERT_TRUE(BlockBitSet::fits(lo, hi));
  checkBox(lo, hi);
}

// The raster-order twin of a dense set: a step along an axis adds that axis's stride wherever
// it goes, and its bits united into the set (in two block ranges, as threads unite them) are
// the voxels marked, at block borders, the box's corners and a block's every row and layer.
TEST(BlockBitSet, RasterOrderBitsUniteIntoTheVoxelsMarked) {
  const Eigen::Vector3i lo(-37, -5, 3), hi(60, 41, 90);
  BlockBitSet bits(lo, hi);
  ASSERT_TRUE(bits.dense());
  LinearBits linear(bits);
  const Eigen::Vector3i first = bits.voxelMin(), last = bits.voxelMax();
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> x(first.x(), last.x()), y(first.y(), last.y()), z(first.z(), last.z());
  std::vector<Eigen::Vector3i> voxels{first, last, Eigen::Vector3i(first.x(), last.y(), first.z()), Eigen::Vector3i(7, 7, 7),
                                      Eigen::Vector3i(8, 8, 8), Eigen::Vector3i(-1, 0, 15), Eigen::Vector3i(0, -1, 16)};
  for (int i = 0; i < 8; ++i) voxels.emplace_back(i, 16 + i, 40 + (i * 3) % 8);  // each row and layer of a block
  for (int i = 0; i < 5000; ++i) voxels.emplace_back(x(rng), y(rng), z(rng));
  std::set<VoxelTuple> expected;
  for (const Eigen::Vector3i& v : voxels) {
    const std::uint32_t n = linear.numberOf(v);
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3i next = v;
      next[a] += 1;
      if (next[a] <= last[a]) {
        EXPECT_EQ(linear.numberOf(next), n + linear.stride(a));
      }
    }
    linear.words()[n >> 6] |= std::uint64_t{1} << (n & 63);
    expected.emplace(v.x(), v.y(), v.z());
  }
  bits.insert(Eigen::Vector3i(0, 0, 50));  // a voxel the set holds already stays
  expected.emplace(0, 0, 50);
  const std::size_t half = bits.blockCount() / 2;
  linear.unite(bits, 0, half);
  linear.unite(bits, half, bits.blockCount());
  EXPECT_EQ(contents(bits), expected);
}
