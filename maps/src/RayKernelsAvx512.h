#pragma once

// The AVX-512 kernels behind RayKernels.h (the walkers in RayKernelsAvx512.cpp, the keys and ray
// starts they walk from in RayStartsAvx512.cpp), for its dispatch only: call them only where
// kernelsMayUse(KernelLevel::avx512) holds, and the walkers only on a dense bit set or a sparse
// one of up to kMaxLaneBlocks blocks (their bit numbers are 32-bit).
#include "RayKernels.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define RANGEMAP_HAVE_AVX512_RAYS 1
#endif

namespace rangemap::detail {

/// Sets a voxel in the bits when they hold it; hands it to `outside` otherwise (also when there
/// are no bits at all).
struct BoxMarker {
  BlockBitSet* free;
  const std::function<void(const VoxelIndex&)>& outside;

  void operator()(const VoxelIndex& v) const {
    if (free && free->contains(v)) {
      free->insert(v);
    } else {
      outside(v);
    }
  }
};

constexpr std::size_t kMaxLaneBlocks = std::size_t{1} << 23;

#ifdef RANGEMAP_HAVE_AVX512_RAYS
[[gnu::target("avx512f,avx512vl")]] PointKeys keysOfPointsAvx512(const OctoMapKeying& keying, const Eigen::Vector3f* points,
                                                                 std::size_t n, std::uint64_t* keys);
/// `xyz`: the ends' coordinates, three floats an end.
[[gnu::target("avx512f,avx512vl")]] RayStarts startRaysAvx512(const OctoMapKeying& keying, const octomap::point3d& origin,
                                                              const float* xyz, std::size_t n, OctoMapKeying::RayWalk* walks,
                                                              bool* traced, std::uint32_t* end_runs);
[[gnu::target("avx512f,avx512vl")]] void markRayKeysAvx512(const OctoMapKeying::RayWalk* walks, std::size_t n,
                                                           const BoxMarker& mark, BitSetSharing sharing, LinearBits* linear);
[[gnu::target("avx512f,avx512vl")]] void markVoxelWalksAvx512(const VoxelWalk* walks, std::size_t n,
                                                              const BoxMarker& mark, BitSetSharing sharing);
#endif

}  // namespace rangemap::detail
