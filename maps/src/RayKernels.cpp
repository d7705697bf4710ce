#include "RayKernels.h"
#include "RayKernelsAvx512.h"

#include <rangemap/core/KernelLevel.h>

namespace rangemap::detail {
namespace {

#ifdef RANGEMAP_HAVE_AVX512_RAYS
bool vectorWalkers() { return kernelsMayUse(KernelLevel::avx512); }
#endif

void markRayKeysScalar(const OctoMapKeying::RayWalk* walks, std::size_t n, const BoxMarker& mark) {
  for (std::size_t i = 0; i < n; ++i) {
    OctoMapKeying::RayWalk w = walks[i];
    if (w.current == w.end) continue;
    do {
      mark(voxelIndexOfKey(w.current));
    } while (OctoMapKeying::nextRayKey(w));
  }
}

void markVoxelWalksScalar(const VoxelWalk* walks, std::size_t n, const BoxMarker& mark) {
  for (std::size_t i = 0; i < n; ++i) {
    VoxelWalk w = walks[i];
    mark(w.current);
    while (w.steps > 0) {
      stepVoxelWalk(w);
      mark(w.current);
    }
  }
}

}  // namespace

void startRays(const OctoMapKeying& keying, const octomap::point3d& origin, const octomap::point3d* ends, std::size_t n,
               OctoMapKeying::RayWalk* walks, bool* traced) {
#ifdef RANGEMAP_HAVE_AVX512_RAYS
  if (vectorWalkers()) return startRaysAvx512(keying, origin, ends, n, walks, traced);
#endif
  for (std::size_t i = 0; i < n; ++i) traced[i] = keying.startRay(origin, ends[i], walks[i]);
}

void markRayKeys(const OctoMapKeying::RayWalk* walks, std::size_t n, BlockBitSet* free,
                 const std::function<void(const octomap::OcTreeKey&)>& outside) {
  const std::function<void(const VoxelIndex&)> to_key = [&](const VoxelIndex& v) {
    outside(keyOfVoxelIndex(v));
  };
  const BoxMarker mark{free, to_key};
#ifdef RANGEMAP_HAVE_AVX512_RAYS
  // The gather needs every block's words in place (boxes up to 2^26 voxels).
  if (free && free->dense() && vectorWalkers()) return markRayKeysAvx512(walks, n, mark);
#endif
  markRayKeysScalar(walks, n, mark);
}

void markVoxelWalks(const VoxelWalk* walks, std::size_t n, BlockBitSet* free,
                    const std::function<void(const VoxelIndex&)>& outside, BitSetSharing sharing) {
  const BoxMarker mark{free, outside};
#ifdef RANGEMAP_HAVE_AVX512_RAYS
  if (free && free->dense() && vectorWalkers()) return markVoxelWalksAvx512(walks, n, mark, sharing);
#else
  (void)sharing;
#endif
  markVoxelWalksScalar(walks, n, mark);
}

}  // namespace rangemap::detail
