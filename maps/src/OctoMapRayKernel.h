#pragma once

#include "BlockBitSet.h"

#include <rangemap/maps/OctoMapRays.h>

#include <cstddef>
#include <functional>

namespace rangemap::detail {

/// Which walker traces OctoMap-exact free space: picked from the CPU, or forced (tests check
/// that both give the same keys).
enum class RayKernel { automatic, scalar, avx512 };
void setRayKernel(RayKernel kernel);
/// The walker that runs: scalar or avx512 (never automatic).
RayKernel activeRayKernel();

/// Marks in `free` every key that OctoMapKeying::forEachRayKey visits for each started walk
/// (startRay's result; walks of one voxel mark nothing), and hands keys outside free's box to
/// `outside`. Thread-safe on `free` (many threads may walk into it at once).
void markRayKeys(const OctoMapKeying::RayWalk* walks, std::size_t n, BlockBitSet& free,
                 const std::function<void(const octomap::OcTreeKey&)>& outside);

}  // namespace rangemap::detail
