#pragma once

#include <rangemap/core/KeyBox.h>
#include <rangemap/core/VoxelIndex.h>

#include <cstddef>
#include <cstdint>

namespace rangemap::detail {

/// Marks a point whose voxel is outside the addressable range.
constexpr std::uint64_t kNoEnd = ~std::uint64_t{0};

/// The voxel box of a run of points and how many of them were addressable.
struct EndVoxelBox {
  KeyBox box;
  std::size_t valid = 0;
};

/// ends[i] = the packed voxel index (packVoxelIndex) of points[i], or kNoEnd when voxelIndexOf
/// rejects it; returns their box. The per-point pass of ray casting: written without branches
/// so that it vectorises, with an AVX2 version chosen at run time where the CPU has it.
EndVoxelBox packEndVoxels(const Eigen::Vector3f* points, std::size_t n, double inv_resolution, std::uint64_t* ends);

}  // namespace rangemap::detail
