// The AVX-512 free-space walkers: eight rays a step, visiting exactly the scalar walkers' voxels.
// Their set-up (keys of end points, ray starts) is in RayStartsAvx512.cpp.
#include "RayKernelsAvx512.h"

#ifdef RANGEMAP_HAVE_AVX512_RAYS

#include "BitNumbering.h"
#include "LaneMarkers.h"  // also turns off GCC 12's false uninitialised warnings in intrinsics

#include <algorithm>
#include <cstdint>
#include <vector>

namespace rangemap::detail {
namespace {

/// Per-lane state of the eight walks in flight: distances to the next border and their steps,
/// current and end voxel, step per axis, and either the ray's length (OctoMap walks) or the
/// steps left (VoxelMap walks). Lanes start from zeros.
struct LaneRegisters {
  __m512d T[3], D[3], L;
  __m256i C[3], E[3], S[3], left;

  [[gnu::target("avx512f,avx512vl")]] LaneRegisters() {
    for (int k = 0; k < 3; ++k) {
      T[k] = D[k] = _mm512_setzero_pd();
      C[k] = E[k] = S[k] = _mm256_setzero_si256();
    }
    L = _mm512_setzero_pd();
    left = _mm256_setzero_si256();
  }
};

/// Puts a walk's border distances, voxels and steps into lane l (OctoMap and VoxelMap walks
/// name them alike) with masked broadcasts from the walk itself: writing lanes to arrays and
/// reading them back as vectors stalled every refill on store-to-load forwarding.
template <class Walk>
[[gnu::target("avx512f,avx512vl"), gnu::always_inline]] inline void putLane(LaneRegisters& r, int l, const Walk& w) {
  const auto m = __mmask8(1u << l);
  for (int a = 0; a < 3; ++a) {
    r.T[a] = _mm512_mask_mov_pd(r.T[a], m, _mm512_set1_pd(w.t_max[a]));
    r.D[a] = _mm512_mask_mov_pd(r.D[a], m, _mm512_set1_pd(w.t_delta[a]));
    r.C[a] = _mm256_mask_set1_epi32(r.C[a], m, int(w.current[a]));
    r.E[a] = _mm256_mask_set1_epi32(r.E[a], m, int(w.end[a]));
    r.S[a] = _mm256_mask_set1_epi32(r.S[a], m, w.step[a]);
  }
}

/// Gives every lane a walk (fill(l) puts the next one into lane l, false when none are left)
/// and returns the lanes that have one.
template <class Fill>
[[gnu::target("avx512f,avx512vl"), gnu::always_inline]] inline __mmask8 fillLanes(Fill&& fill) {
  __mmask8 active = 0;
  for (int l = 0; l < 8; ++l) {
    if (fill(l)) active = __mmask8(active | (1u << l));
  }
  return active;
}

/// Gives the lanes in `done` their next walk; lanes left without one leave `active`.
template <class Fill>
[[gnu::target("avx512f,avx512vl"), gnu::always_inline]] inline void refillLanes(unsigned done, __mmask8& active, Fill&& fill) {
  for (unsigned m = done; m; m &= m - 1) {
    const int l = __builtin_ctz(m);
    if (!fill(l)) active = __mmask8(active & ~(1u << l));
  }
}

/// Per active lane, the axis whose border is nearest, as both walkers choose it (the scalar rule:
/// x when t_x < t_y and t_x < t_z, else z when t_x < t_y, else y when t_y < t_z, else z), as
/// compares masked by compares: x when t_x < t_y and t_x < t_z, y when t_y ≤ t_x and t_y < t_z,
/// z when t_z ≤ t_x and t_z ≤ t_y (the same choice for ordered values; the distances are never
/// NaN). The masks stay in mask registers: this is the loops' critical path (distances → axis →
/// distances), which a round trip through general registers lengthened.
[[gnu::target("avx512f,avx512vl"), gnu::always_inline]] inline void nearestAxisMasks(const __m512d (&T)[3], __mmask8 active,
                                                                                    __mmask8 (&along)[3]) {
  along[0] = _mm512_mask_cmp_pd_mask(_mm512_mask_cmp_pd_mask(active, T[0], T[1], _CMP_LT_OQ), T[0], T[2], _CMP_LT_OQ);
  along[1] = _mm512_mask_cmp_pd_mask(_mm512_mask_cmp_pd_mask(active, T[1], T[0], _CMP_LE_OQ), T[1], T[2], _CMP_LT_OQ);
  along[2] = _mm512_mask_cmp_pd_mask(_mm512_mask_cmp_pd_mask(active, T[2], T[0], _CMP_LE_OQ), T[2], T[1], _CMP_LE_OQ);
}

/// Why a stepping loop handed its lanes back: lanes whose walk is over (to refill) and lanes
/// whose voxel lies outside the bits (to mark in scalars), either or both possibly none when
/// the marker's queue is full.
struct LaneExit {
  unsigned done = 0, outside = 0;
};

/// The coordinates of the lanes in `lanes`, for the rare scalar fall-backs.
template <class Visit>
[[gnu::target("avx512f,avx512vl")]] void forEachLane(const __m256i (&C)[3], unsigned lanes, Visit&& visit) {
  alignas(32) int k[3][8];
  for (int a = 0; a < 3; ++a) _mm256_store_si256(reinterpret_cast<__m256i*>(k[a]), C[a]);
  for (unsigned m = lanes; m; m &= m - 1) {
    const int l = __builtin_ctz(m);
    visit(k[0][l], k[1][l], k[2][l]);
  }
}

/// The walks of a batch handed to the lanes in turn (putLane), skipping those with no step to
/// take. Call-free, so that the stepping loops refill lanes without leaving registers: each
/// walk's first voxel is marked before the lanes start (markFirstVoxels).
struct KeyWalkFeed {
  const OctoMapKeying::RayWalk* walks;
  std::size_t n, next = 0;

  [[gnu::target("avx512f,avx512vl"), gnu::always_inline]] bool fill(LaneRegisters& r, int l) {
    while (next < n) {
      const OctoMapKeying::RayWalk& w = walks[next++];
      if (w.current == w.end) continue;
      putLane(r, l, w);
      r.L = _mm512_mask_mov_pd(r.L, __mmask8(1u << l), _mm512_set1_pd(double(w.length)));
      return true;
    }
    return false;
  }
  static bool stepsFrom(const OctoMapKeying::RayWalk& w) { return w.current != w.end; }
  static VoxelIndex firstVoxel(const OctoMapKeying::RayWalk& w) { return voxelIndexOfKey(w.current); }
};

struct VoxelWalkFeed {
  const VoxelWalk* walks;
  std::size_t n, next = 0;

  [[gnu::target("avx512f,avx512vl"), gnu::always_inline]] bool fill(LaneRegisters& r, int l) {
    while (next < n) {
      const VoxelWalk& w = walks[next++];
      if (w.steps == 0) continue;
      putLane(r, l, w);
      r.left = _mm256_mask_set1_epi32(r.left, __mmask8(1u << l), w.steps);
      return true;
    }
    return false;
  }
  // A VoxelMap walk marks its first voxel even with no step to take; an OctoMap walk does not.
  static bool stepsFrom(const VoxelWalk&) { return true; }
  static VoxelIndex firstVoxel(const VoxelWalk& w) { return w.current; }
};

/// Marks each walk's first voxel, as the scalar walkers do, once per run of equal ones: the
/// walks of a scan all start at its origin.
template <class Feed, class Walk>
void markFirstVoxels(const Walk* walks, std::size_t n, const BoxMarker& mark) {
  const decltype(Walk::current)* last = nullptr;  // compared as the walks hold it, not as a VoxelIndex made per walk
  for (std::size_t i = 0; i < n; ++i) {
    if (!Feed::stepsFrom(walks[i]) || (last && *last == walks[i].current)) continue;
    mark(Feed::firstVoxel(walks[i]));
    last = &walks[i].current;
  }
}

/// The OctoMap walks' steps (markRayKeysAvx512), refilling lanes as walks end, until a lane's
/// voxel lies outside the bits, the marker's queue is full or no walk is left. No call inside,
/// so the lanes and the marker's words stay in registers: a call on the refill path made the
/// compiler keep them on the stack, stored and loaded again on every step. Lanes in exit.done
/// are left for the caller to refill (after it has marked the outside ones, whose coordinates a
/// refill would overwrite). Marker: GatheredWordMarker on a dense set, LaneWordMarker on a sparse one.
template <class Marker>
[[gnu::target("avx512f,avx512vl"), gnu::noinline]] LaneExit stepKeyLanes(LaneRegisters& lanes, Marker& marker, KeyWalkFeed& feed,
                                                                         __mmask8& active_lanes) {
  LaneRegisters r = lanes;
  typename Marker::Lanes words = marker.lanes;
  KeyWalkFeed f = feed;
  __mmask8 active = active_lanes;
  const __m256i key_mask = _mm256_set1_epi32(0xFFFF);  // keys are 16-bit and wrap as OctoMap's do
  auto fill = [&](int l) __attribute__((target("avx512f,avx512vl"), always_inline)) { return f.fill(r, l); };
  LaneExit exit;
  while (active && Marker::hasRoom(words)) {
    __mmask8 along[3];
    nearestAxisMasks(r.T, active, along);
    for (int a = 0; a < 3; ++a) {
      r.C[a] = _mm256_and_si256(_mm256_mask_add_epi32(r.C[a], along[a], r.C[a], r.S[a]), key_mask);
      r.T[a] = _mm512_mask_add_pd(r.T[a], along[a], r.T[a], r.D[a]);
    }
    const __mmask8 at_end = __mmask8(_mm256_cmpeq_epi32_mask(r.C[0], r.E[0]) & _mm256_cmpeq_epi32_mask(r.C[1], r.E[1]) &
                                     _mm256_cmpeq_epi32_mask(r.C[2], r.E[2]));
    const __m512d t_min = _mm512_min_pd(_mm512_min_pd(r.T[0], r.T[1]), r.T[2]);
    const __mmask8 go = __mmask8(active & ~at_end & _mm512_cmp_pd_mask(t_min, r.L, _CMP_LE_OQ));
    const unsigned done = unsigned(active & ~go);
    if (go) {
      if (const unsigned outside = marker.mark(words, r.C, go)) {
        exit = {done, outside};
        break;
      }
    }
    if (done) refillLanes(done, active, fill);
  }
  lanes = r;
  marker.lanes = words;
  feed = f;
  active_lanes = active;
  return exit;
}

/// Per-lane state of the eight walks in flight by bit number: distances to the next border and
/// their steps, the current voxel's number, the steps left (RayWalk::steps: these walks end by
/// meeting their end's voxel, after a known number of steps), and per axis what a step adds to
/// the number inside a block and out of it, and which bits of the number, masked by the axis's
/// seven units, show that the next step leaves the block.
struct NumberLanes {
  __m512d T[3], D[3];
  __m256i number, left, inner[3], cross[3], last[3];

  [[gnu::target("avx512f,avx512vl")]] NumberLanes() {
    for (int a = 0; a < 3; ++a) {
      T[a] = D[a] = _mm512_setzero_pd();
      inner[a] = cross[a] = last[a] = _mm256_setzero_si256();
    }
    number = left = _mm256_setzero_si256();
  }
};

/// The confined walks of a batch whose steps are known (RayWalk::steps) handed to the number
/// lanes in turn; the others' indices are listed in `unconfined` for the coordinate lanes
/// (stepKeyLanes), which end walks as OctoMap does. Call-free, as KeyWalkFeed.
struct NumberWalkFeed {
  const OctoMapKeying::RayWalk* walks;
  std::size_t n;
  const BitNumbering* numbering;
  std::uint32_t* unconfined;
  std::size_t next = 0, unconfined_count = 0;
  // The last walk's start, its number and whether the set holds it: a scan's walks share one.
  // (The number of a start not held is meaningless and unused; computing it unconditionally
  // kept the refill 3% faster a TUM frame than a test.)
  octomap::OcTreeKey start{0, 0, 0};
  bool start_held = numbering->holds(start);
  std::uint32_t start_number = numbering->of(start);

  template <bool kLinear>
  [[gnu::target("avx512f,avx512vl"), gnu::always_inline]] bool fill(NumberLanes& r, int l) {
    while (next < n) {
      const OctoMapKeying::RayWalk& w = walks[next++];
      if (w.current == w.end) continue;
      if (w.current != start) {
        start = w.current;
        start_held = numbering->holds(start);
        start_number = numbering->of(start);
      }
      if (w.steps == 0 || !start_held || !numbering->holds(w.end)) {
        unconfined[unconfined_count++] = std::uint32_t(next - 1);
        continue;
      }
      const auto m = __mmask8(1u << l);
      for (int a = 0; a < 3; ++a) {
        r.T[a] = _mm512_mask_mov_pd(r.T[a], m, _mm512_set1_pd(w.t_max[a]));
        r.D[a] = _mm512_mask_mov_pd(r.D[a], m, _mm512_set1_pd(w.t_delta[a]));
        const int s = w.step[a] + 1;
        r.inner[a] = _mm256_mask_set1_epi32(r.inner[a], m, numbering->inner[a][s]);
        if constexpr (!kLinear) {
          r.cross[a] = _mm256_mask_set1_epi32(r.cross[a], m, numbering->cross[a][s]);
          r.last[a] = _mm256_mask_set1_epi32(r.last[a], m, numbering->last[a][s]);
        }
      }
      r.number = _mm256_mask_set1_epi32(r.number, m, int(start_number));
      r.left = _mm256_mask_set1_epi32(r.left, m, int(w.steps));
      return true;
    }
    return false;
  }
};

/// stepKeyLanes for confined walks (BitNumbering::holds) of known steps, stepping their bit
/// numbers: the same choice of axis and additions, on numbers that stand for the keys one to
/// one, and the walk over when its steps are taken (where OctoMap's end tests end it). kLinear:
/// raster-order numbers (LinearBits), where a step adds the same wherever it goes.
template <class Marker, bool kLinear>
[[gnu::target("avx512f,avx512vl"), gnu::noinline]] void stepNumberLanes(NumberLanes& lanes, Marker& marker, NumberWalkFeed& feed,
                                                                        __mmask8& active_lanes) {
  NumberLanes r = lanes;
  typename Marker::Lanes words = marker.lanes;
  NumberWalkFeed f = feed;
  __mmask8 active = active_lanes;
  const __m256i block_bits[3] = {_mm256_set1_epi32(7), _mm256_set1_epi32(7 << 3), _mm256_set1_epi32(7 << 6)};
  const __m256i one = _mm256_set1_epi32(1);
  auto fill = [&](int l) __attribute__((target("avx512f,avx512vl"), always_inline)) { return f.template fill<kLinear>(r, l); };
  while (active && Marker::hasRoom(words)) {
    __mmask8 along[3];
    nearestAxisMasks(r.T, active, along);
    if constexpr (kLinear) {
      for (int a = 0; a < 3; ++a) {
        r.number = _mm256_mask_add_epi32(r.number, along[a], r.number, r.inner[a]);
        r.T[a] = _mm512_mask_add_pd(r.T[a], along[a], r.T[a], r.D[a]);
      }
    } else {
      __m256i step = _mm256_setzero_si256();
      for (int a = 0; a < 3; ++a) {
        const __mmask8 leaves = _mm256_mask_cmpeq_epi32_mask(along[a], _mm256_and_si256(r.number, block_bits[a]), r.last[a]);
        step = _mm256_mask_mov_epi32(step, along[a], r.inner[a]);
        step = _mm256_mask_mov_epi32(step, leaves, r.cross[a]);
        r.T[a] = _mm512_mask_add_pd(r.T[a], along[a], r.T[a], r.D[a]);
      }
      r.number = _mm256_add_epi32(r.number, step);
    }
    r.left = _mm256_sub_epi32(r.left, one);
    const __mmask8 go = _mm256_mask_test_epi32_mask(active, r.left, r.left);
    const unsigned done = unsigned(active & ~go);
    if (go) marker.markBits(words, r.number, go);
    if (done) refillLanes(done, active, fill);
  }
  lanes = r;
  marker.lanes = words;
  feed = f;
  active_lanes = active;
}

/// The VoxelMap walks' steps (markVoxelWalksAvx512) as stepKeyLanes steps OctoMap's; also hands
/// back when the marker's queue is full.
[[gnu::target("avx512f,avx512vl"), gnu::noinline]] LaneExit stepVoxelLanes(LaneRegisters& lanes, LaneWordMarker& marker,
                                                                           VoxelWalkFeed& feed, __mmask8& active_lanes) {
  LaneRegisters r = lanes;
  LaneWordMarker::Lanes cache = marker.lanes;
  VoxelWalkFeed f = feed;
  __mmask8 active = active_lanes;
  const __m256i one = _mm256_set1_epi32(1);
  auto fill = [&](int l) __attribute__((target("avx512f,avx512vl"), always_inline)) { return f.fill(r, l); };
  LaneExit exit;
  while (active && LaneWordMarker::hasRoom(cache)) {
    __mmask8 along[3];
    nearestAxisMasks(r.T, active, along);
    // An axis that has already reached the end's coordinate gives way to the first that has not.
    const __mmask8 at[3] = {_mm256_cmpeq_epi32_mask(r.C[0], r.E[0]), _mm256_cmpeq_epi32_mask(r.C[1], r.E[1]),
                            _mm256_cmpeq_epi32_mask(r.C[2], r.E[2])};
    const auto stuck = __mmask8((along[0] & at[0]) | (along[1] & at[1]) | (along[2] & at[2]));
    if (stuck) {
      for (__mmask8& a : along) a = __mmask8(a & ~stuck);
      along[0] = __mmask8(along[0] | (stuck & ~at[0]));
      along[1] = __mmask8(along[1] | (stuck & at[0] & ~at[1]));
      along[2] = __mmask8(along[2] | (stuck & at[0] & at[1]));
    }
    for (int a = 0; a < 3; ++a) {
      r.C[a] = _mm256_mask_add_epi32(r.C[a], along[a], r.C[a], r.S[a]);
      r.T[a] = _mm512_mask_add_pd(r.T[a], along[a], r.T[a], r.D[a]);
    }
    r.left = _mm256_mask_sub_epi32(r.left, active, r.left, one);
    const unsigned outside = marker.mark(cache, r.C, active);
    const unsigned done = unsigned(active & _mm256_cmpeq_epi32_mask(r.left, _mm256_setzero_si256()));
    if (outside) {
      exit = {done, outside};
      break;
    }
    if (done) refillLanes(done, active, fill);
  }
  lanes = r;
  marker.lanes = cache;
  feed = f;
  active_lanes = active;
  return exit;
}

}  // namespace

/// The walks of a batch that the marker's set confines (BitNumbering::holds), stepped by bit
/// number; returns the indices of the others.
template <class Marker, bool kLinear>
[[gnu::target("avx512f,avx512vl")]] std::vector<std::uint32_t> markConfinedWalks(const OctoMapKeying::RayWalk* walks, std::size_t n,
                                                                               Marker& marker, const BitNumbering& numbering) {
  std::vector<std::uint32_t> unconfined(n);
  NumberLanes r;
  NumberWalkFeed feed{walks, n, &numbering, unconfined.data()};
  auto fill = [&](int l) __attribute__((target("avx512f,avx512vl"))) { return feed.template fill<kLinear>(r, l); };
  __mmask8 active = fillLanes(fill);
  while (active) {
    stepNumberLanes<Marker, kLinear>(r, marker, feed, active);
    marker.flushIfFull();
  }
  unconfined.resize(feed.unconfined_count);
  return unconfined;
}

/// The same numbered as the marker marks: in its raster-order bits or in its set's blocks.
template <class Marker>
[[gnu::target("avx512f,avx512vl")]] std::vector<std::uint32_t> markConfinedWalks(const OctoMapKeying::RayWalk* walks, std::size_t n,
                                                                               Marker& marker) {
  if constexpr (Marker::kMayMarkLinearBits) {
    if (marker.linear) return markConfinedWalks<Marker, true>(walks, n, marker, BitNumbering(marker.set, *marker.linear));
  }
  return markConfinedWalks<Marker, false>(walks, n, marker, BitNumbering(marker.set));
}

/// The walks listed, stepped by key, their keys outside the set handed to mark.outside.
template <class Marker>
[[gnu::target("avx512f,avx512vl")]] void markWalksByKey(const OctoMapKeying::RayWalk* walks, const std::vector<std::uint32_t>& listed,
                                                        Marker& marker, const BoxMarker& mark) {
  std::vector<OctoMapKeying::RayWalk> own(listed.size());
  for (std::size_t i = 0; i < listed.size(); ++i) own[i] = walks[listed[i]];
  LaneRegisters r;
  KeyWalkFeed feed{own.data(), own.size()};
  auto fill = [&](int l) __attribute__((target("avx512f,avx512vl"))) { return feed.fill(r, l); };
  __mmask8 active = fillLanes(fill);
  while (active) {
    const LaneExit exit = stepKeyLanes(r, marker, feed, active);
    if (exit.outside) forEachLane(r.C, exit.outside, [&](int x, int y, int z) { mark.outside(VoxelIndex(x, y, z)); });
    marker.flushIfFull();
    if (exit.done) refillLanes(exit.done, active, fill);
  }
}

/// Eight rays stepped together, one per lane of double-precision vectors: the same comparisons,
/// additions and minimum as nextRayKey, so every lane visits exactly the scalar walk's keys. A
/// lane whose ray ends takes the next ray at once. Walks the set confines step their voxels' bit
/// numbers, the rest (near the set's edge or the keys') their keys.
[[gnu::target("avx512f,avx512vl")]] void markRayKeysAvx512(const OctoMapKeying::RayWalk* walks, std::size_t n,
                                                           const BoxMarker& mark, BitSetSharing sharing, LinearBits* linear) {
  markFirstVoxels<KeyWalkFeed>(walks, n, mark);
  auto walk = [&](auto& marker) __attribute__((target("avx512f,avx512vl"))) {
    markWalksByKey(walks, markConfinedWalks(walks, n, marker), marker, mark);
  };
  if (linear && mark.free->dense()) {
    GatheredWordMarker by_number(*mark.free, *linear);
    GatheredWordMarker by_key(*mark.free, sharing);
    markWalksByKey(walks, markConfinedWalks(walks, n, by_number), by_key, mark);
  } else if (mark.free->dense()) {
    GatheredWordMarker marker(*mark.free, sharing);
    walk(marker);
  } else {
    LaneWordMarker marker(*mark.free, sharing);  // no words in place to gather: queued (word, bits) pairs
    walk(marker);
  }
}

/// Eight VoxelMap walks stepped together: the same comparisons, fix-up and additions as
/// stepVoxelWalk, so every lane visits exactly the scalar walk's voxels.
[[gnu::target("avx512f,avx512vl")]] void markVoxelWalksAvx512(const VoxelWalk* walks, std::size_t n, const BoxMarker& mark,
                                                             BitSetSharing sharing) {
  markFirstVoxels<VoxelWalkFeed>(walks, n, mark);
  LaneRegisters r;
  VoxelWalkFeed feed{walks, n};
  auto fill = [&](int l) __attribute__((target("avx512f,avx512vl"))) { return feed.fill(r, l); };
  __mmask8 active = fillLanes(fill);
  LaneWordMarker marker(*mark.free, sharing);
  while (active) {
    const LaneExit exit = stepVoxelLanes(r, marker, feed, active);
    if (exit.outside) forEachLane(r.C, exit.outside, [&](int x, int y, int z) { mark.outside(VoxelIndex(x, y, z)); });
    marker.flushIfFull();
    if (exit.done) refillLanes(exit.done, active, fill);
  }
}

}  // namespace rangemap::detail

#endif
