// The vector free-space walker against forEachRayKey, key by key, on rays chosen to be awkward:
// random directions, axis-parallel and diagonal rays (steps of 0 and ties between axes), rays
// inside one voxel, rays from voxel borders, rays leaving the bit box (keys handed on), long
// and short rays mixed so that lanes refill at different times.
#include "OctoMapRayKernel.h"

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <tuple>
#include <vector>

using namespace rangemap;
using Key = std::tuple<int, int, int>;

namespace {

std::vector<octomap::point3d> awkwardEnds(const octomap::point3d& origin) {
  std::vector<octomap::point3d> ends;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-4.0f, 4.0f), small(-0.02f, 0.02f);
  for (int i = 0; i < 3000; ++i) ends.push_back(origin + octomap::point3d(u(rng), u(rng), u(rng)));
  for (int i = 0; i < 300; ++i) ends.push_back(origin + octomap::point3d(small(rng), small(rng), small(rng)));
  for (float d : {0.05f, 0.1f, 1.0f, 3.3f, -2.5f}) {
    ends.push_back(origin + octomap::point3d(d, 0, 0));
    ends.push_back(origin + octomap::point3d(0, d, 0));
    ends.push_back(origin + octomap::point3d(0, 0, d));
    ends.push_back(origin + octomap::point3d(d, d, 0));
    ends.push_back(origin + octomap::point3d(d, d, d));
    ends.push_back(origin + octomap::point3d(-d, d, 0.5f * d));
  }
  ends.push_back(origin);
  return ends;
}

}  // namespace

TEST(RayKernel, VectorWalkerVisitsExactlyTheScalarKeys) {
  const OctoMapKeying keying(0.05);
  for (const octomap::point3d& origin : {octomap::point3d(0.0f, 0.0f, 0.0f), octomap::point3d(0.125f, -0.3f, 1.1f),
                                        octomap::point3d(0.05f, 0.1f, -0.15f)}) {
    const auto ends = awkwardEnds(origin);
    std::set<Key> expected;
    std::vector<OctoMapKeying::RayWalk> walks;
    for (const auto& e : ends) {
      OctoMapKeying::RayWalk w;
      ASSERT_TRUE(keying.startRay(origin, e, w));
      walks.push_back(w);
      keying.forEachRayKey(origin, e, [&](const octomap::OcTreeKey& k) { expected.emplace(k[0], k[1], k[2]); });
    }
    // A box that holds only part of the keys: the rest must come out through `outside`.
    octomap::OcTreeKey o;
    ASSERT_TRUE(keying.coordToKeyChecked(origin, o));
    const Eigen::Vector3i lo(o[0] - 40, o[1] - 50, o[2] - 30), hi(o[0] + 60, o[1] + 45, o[2] + 70);
    for (const detail::RayKernel kernel : {detail::RayKernel::scalar, detail::RayKernel::avx512}) {
      detail::setRayKernel(kernel);
      if (kernel == detail::RayKernel::avx512 && detail::activeRayKernel() != detail::RayKernel::avx512) {
        std::printf("note: no AVX-512 on this CPU; the vector walker is not checked here\n");
        continue;
      }
      detail::BlockBitSet bits(lo, hi);
      std::set<Key> got, outside;
      detail::markRayKeys(walks.data(), walks.size(), bits,
                          [&](const octomap::OcTreeKey& k) { outside.emplace(k[0], k[1], k[2]); });
      bits.forEach([&](const Eigen::Vector3i& v) { got.emplace(v.x(), v.y(), v.z()); });
      EXPECT_FALSE(outside.empty());
      for (const Key& k : outside) {
        EXPECT_FALSE(bits.contains({std::get<0>(k), std::get<1>(k), std::get<2>(k)}));
        got.insert(k);
      }
      EXPECT_EQ(got, expected) << (kernel == detail::RayKernel::scalar ? "scalar" : "avx512");
    }
    detail::setRayKernel(detail::RayKernel::automatic);
  }
}
