#pragma once

// The AVX-512 walkers' markers (RayKernelsAvx512.cpp, their one user): how eight lanes' voxels
// are set in a BlockBitSet, step by step.
#include "LinearBits.h"
#include "RayKernelsAvx512.h"

#ifdef RANGEMAP_HAVE_AVX512_RAYS

#include <cstdint>

#include "QuietIntrinsicWarnings.h"

namespace rangemap::detail {

/// Where the lanes' voxels (coordinates C, in grid or key units) lie in a BlockBitSet, numbered
/// as in its all-blocks layout: bit = block index << 9 | x & 7 | (y & 7) << 3 | (z & 7) << 6 (in
/// 32 bits, so for sets of up to kMaxLaneBlocks blocks).
struct DenseBitIndex {
  __m256i lo[3], dims[3];

  [[gnu::target("avx512f,avx512vl")]] explicit DenseBitIndex(const BlockBitSet& b) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = _mm256_set1_epi32(b.blockMin()[a]);
      dims[a] = _mm256_set1_epi32(b.blockDims()[a]);
    }
  }

  /// Of the lanes at C: their bits, the words holding them, and which of the lanes in `go` the
  /// set holds.
  struct LaneBits {
    __m256i index, word;
    __mmask8 inside;
  };
  [[gnu::target("avx512f,avx512vl"), gnu::always_inline]] LaneBits of(const __m256i (&C)[3], __mmask8 go) const {
    LaneBits b;
    b.inside = go;
    b.index = (*this)(C, b.inside);
    b.word = wordOf(b.index);
    return b;
  }

  /// The bits of the lanes at C; `inside` keeps those of its lanes whose voxel the set holds.
  [[gnu::target("avx512f,avx512vl"), gnu::always_inline]] __m256i operator()(const __m256i (&C)[3], __mmask8& inside) const {
    const __m256i seven = _mm256_set1_epi32(7);
    __m256i d[3];
    for (int a = 0; a < 3; ++a) {
      d[a] = _mm256_sub_epi32(_mm256_srai_epi32(C[a], 3), lo[a]);
      inside = __mmask8(inside & _mm256_cmplt_epu32_mask(d[a], dims[a]));
    }
    const __m256i block =
        _mm256_add_epi32(d[0], _mm256_mullo_epi32(dims[0], _mm256_add_epi32(d[1], _mm256_mullo_epi32(dims[1], d[2]))));
    const __m256i local = _mm256_or_si256(
        _mm256_and_si256(C[0], seven),
        _mm256_or_si256(_mm256_slli_epi32(_mm256_and_si256(C[1], seven), 3), _mm256_slli_epi32(_mm256_and_si256(C[2], seven), 6)));
    return _mm256_or_si256(_mm256_slli_epi32(block, 9), local);
  }

  /// The 32-bit half of the set's words holding each bit (the words are little-endian), and
  /// each bit within it.
  [[gnu::target("avx512f,avx512vl"), gnu::always_inline]] static __m256i halfWordOf(__m256i index) { return _mm256_srli_epi32(index, 5); }
  [[gnu::target("avx512f,avx512vl"), gnu::always_inline]] static __m256i halfWordBitOf(__m256i index) {
    return _mm256_sllv_epi32(_mm256_set1_epi32(1), _mm256_and_si256(index, _mm256_set1_epi32(31)));
  }
  /// The 64-bit word holding each bit, and each bit within its word.
  [[gnu::target("avx512f,avx512vl"), gnu::always_inline]] static __m256i wordOf(__m256i index) { return _mm256_srli_epi32(index, 6); }
  [[gnu::target("avx512f,avx512vl"), gnu::always_inline]] static __m512i bitOf(__m256i index) {
    return _mm512_sllv_epi64(_mm512_set1_epi64(1), _mm512_cvtepu32_epi64(_mm256_and_si256(index, _mm256_set1_epi32(63))));
  }
};

/// The VoxelMap walker's marker: sets the lanes' voxels in a BlockBitSet (either layout: the
/// words are reached through their blocks) without reading the set on the way. Each lane ORs its voxels' bits into a word of its own while it stays
/// within one 64-bit word of the set, and queues the (word, bits) pair when it moves on to
/// another; the queue is ORed into the set when full and when the marker goes. Whether a
/// VoxelMap walk's step finds a new voxel is close to a coin toss (one ray per distinct end
/// voxel, so many rays end in fresh space): testing each step against the set, as
/// GatheredWordMarker does, took a gather of the lanes' words on nearly every step, which
/// cost more than queueing the pairs (about a third of the lanes move to another word per step:
/// a word is 8×8 voxels of one z).
struct LaneWordMarker {
  static constexpr unsigned kQueue = 1024;
  /// What changes step by step. The stepping loop (stepVoxelLanes) copies it into locals and
  /// back: as a member it lived in memory, since the queue's vector stores may alias it.
  struct Lanes {
    __m512i bits;
    __m256i word;
    unsigned queued = 0;
  };
  BlockBitSet& set;
  static constexpr bool kMayMarkLinearBits = false;  // marks the set itself
  bool exclusive;
  DenseBitIndex bit_index;
  Lanes lanes;
  alignas(64) std::uint64_t queued_bits[kQueue + 8];  // room for a whole vector past kQueue
  alignas(32) std::uint32_t queued_word[kQueue + 8];

  [[gnu::target("avx512f,avx512vl")]] LaneWordMarker(BlockBitSet& b, BitSetSharing sharing)
      : set(b), exclusive(sharing == BitSetSharing::exclusive), bit_index(b) {
    lanes.bits = _mm512_setzero_si512();
    lanes.word = _mm256_set1_epi32(-1);
  }
  LaneWordMarker(const LaneWordMarker&) = delete;
  LaneWordMarker& operator=(const LaneWordMarker&) = delete;
  [[gnu::target("avx512f,avx512vl")]] ~LaneWordMarker() {
    queueLaneWords(lanes, __mmask8(_mm512_test_epi64_mask(lanes.bits, lanes.bits)));
    setQueuedBits();
  }

  bool queueFull() const { return lanes.queued >= kQueue; }
  /// Between stepping loops: sets the queued bits once the queue is full.
  void flushIfFull() {
    if (queueFull()) setQueuedBits();
  }
  /// Whether a stepping loop may take another step: room in the queue for a step's eight pairs.
  static bool hasRoom(const Lanes& c) { return c.queued < kQueue; }

  /// Queues the words of the lanes in `m` and their bits.
  [[gnu::target("avx512f,avx512vl"), gnu::always_inline]] void queueLaneWords(Lanes& c, __mmask8 m) {
    // Compressed in registers, then stored whole: a compress-store to memory is slow on AMD.
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(queued_word + c.queued), _mm256_maskz_compress_epi32(m, c.word));
    _mm512_storeu_si512(queued_bits + c.queued, _mm512_maskz_compress_epi64(m, c.bits));
    c.queued += unsigned(__builtin_popcount(m));
  }

  void setQueuedBits() {
    if (exclusive) {
      for (unsigned i = 0; i < lanes.queued; ++i) set.orIndexedWordExclusive(queued_word[i], queued_bits[i]);
    } else {
      for (unsigned i = 0; i < lanes.queued; ++i) set.orIndexedWord(queued_word[i], queued_bits[i]);
    }
    lanes.queued = 0;
  }

  /// Marks the lanes in `go` at C with the lanes' words c (the stepping loop's copy of `lanes`);
  /// returns the lanes outside the set.
  [[gnu::target("avx512f,avx512vl"), gnu::always_inline]] unsigned mark(Lanes& c, const __m256i (&C)[3], __mmask8 go) {
    const DenseBitIndex::LaneBits at = bit_index.of(C, go);
    markBits(c, at.index, at.inside);
    return unsigned(go & ~at.inside);
  }
  /// Marks bits `index` (in the set) of the lanes in `go`.
  [[gnu::target("avx512f,avx512vl"), gnu::always_inline]] void markBits(Lanes& c, __m256i index, __mmask8 go) {
    const __m256i word = DenseBitIndex::wordOf(index);
    const __mmask8 moved = __mmask8(go & ~_mm256_cmpeq_epi32_mask(word, c.word));
    queueLaneWords(c, __mmask8(moved & _mm512_test_epi64_mask(c.bits, c.bits)));
    c.word = _mm256_mask_mov_epi32(c.word, moved, word);
    const __m512i kept = _mm512_maskz_mov_epi64(__mmask8(~moved), c.bits);
    c.bits = _mm512_mask_or_epi64(kept, go, kept, DenseBitIndex::bitOf(index));
  }
};

/// The OctoMap walker's marker: most of its voxels are set already (many rays per end voxel,
/// all sharing the voxels near the sensor), so each step's voxels are tested against the set
/// and memory is written one lane at a time only for new ones. Every step gathers the 32-bit
/// halves of the lanes' words (a little faster than gathering whole words): a gather costs the
/// same whatever its mask on the cores measured, and two thirds of a TUM frame's steps leave
/// their word (a word is 8×8 voxels of one z, the camera looks along z), so keeping each lane's
/// last word to skip the gather saved nothing and cost a compare and a branch a step. A word
/// read one step ago can only lack bits set since (never show a bit that is not set), so a
/// clear bit is set in memory, where it may be set already. Here LaneWordMarker's pairs, nearly
/// all redundant, cost more than the gathers.
struct GatheredWordMarker {
  /// What changes step by step; copied by the stepping loop (stepKeyLanes) as LaneWordMarker's.
  struct Lanes {
    const std::uint64_t* set_words;  // in a register: reading it through `set` each step delayed the gathers
    __m256i words;  // the half-words gathered for the pending voxels
    // A step's voxels are tested against their words one step late, so that the branch on the
    // result waits on the previous step's gather, not on this one's.
    __m256i pending_index;
    __m256i pending_bit;
    __mmask8 pending = 0;
  };
  BlockBitSet& set;
  bool exclusive;
  DenseBitIndex bit_index;
  Lanes lanes;
  static constexpr bool kMayMarkLinearBits = true;
  LinearBits* linear = nullptr;  // when bits are numbered and marked there (markBits only), not in `set`

  [[gnu::target("avx512f,avx512vl")]] GatheredWordMarker(BlockBitSet& b, BitSetSharing sharing)
      : set(b), exclusive(sharing == BitSetSharing::exclusive), bit_index(b) {
    lanes.set_words = b.denseWords();
    lanes.words = _mm256_setzero_si256();
    lanes.pending_index = _mm256_setzero_si256();
    lanes.pending_bit = _mm256_setzero_si256();
  }
  /// Marks by number in this thread's raster-order twin of the dense set b.
  [[gnu::target("avx512f,avx512vl")]] GatheredWordMarker(BlockBitSet& b, LinearBits& l)
      : GatheredWordMarker(b, BitSetSharing::exclusive) {
    linear = &l;
    lanes.set_words = l.words();
  }
  GatheredWordMarker(const GatheredWordMarker&) = delete;
  GatheredWordMarker& operator=(const GatheredWordMarker&) = delete;
  [[gnu::target("avx512f,avx512vl")]] ~GatheredWordMarker() { setPendingBits(lanes); }

  /// A stepping loop may always take another step, and nothing waits between loops: nothing is queued.
  static constexpr bool hasRoom(const Lanes&) { return true; }
  void flushIfFull() {}

  /// Sets the pending voxels' bits that their words do not show set.
  [[gnu::target("avx512f,avx512vl"), gnu::always_inline]] void setPendingBits(Lanes& c) const {
    if (const __mmask8 fresh = _mm256_mask_testn_epi32_mask(c.pending, c.words, c.pending_bit)) {
      alignas(32) std::uint32_t bits[8];
      _mm256_store_si256(reinterpret_cast<__m256i*>(bits), c.pending_index);
      for (unsigned m = fresh; m; m &= m - 1) {
        if (linear) {
          const std::uint32_t i = bits[__builtin_ctz(m)];
          linear->words()[i >> 6] |= std::uint64_t{1} << (i & 63);
        } else if (exclusive) {
          set.insertDenseBitExclusive(bits[__builtin_ctz(m)]);
        } else {
          set.insertDenseBit(bits[__builtin_ctz(m)]);
        }
      }
    }
    c.pending = 0;
  }

  /// Marks the lanes in `go` at C with c (the stepping loop's copy of `lanes`); returns the
  /// lanes outside the set.
  [[gnu::target("avx512f,avx512vl"), gnu::always_inline]] unsigned mark(Lanes& c, const __m256i (&C)[3], __mmask8 go) {
    const DenseBitIndex::LaneBits at = bit_index.of(C, go);
    markBits(c, at.index, at.inside);
    return unsigned(go & ~at.inside);
  }
  /// Marks bits `index` (in the set) of the lanes in `go`.
  [[gnu::target("avx512f,avx512vl"), gnu::always_inline]] void markBits(Lanes& c, __m256i index, __mmask8 go) const {
    // The previous step's voxels, before their words are replaced.
    setPendingBits(c);
    // Gathered into zeros (a lane outside has nothing pending): merging into the last words
    // would chain every gather to the previous step's.
    c.words = _mm256_mmask_i32gather_epi32(_mm256_setzero_si256(), go, DenseBitIndex::halfWordOf(index), c.set_words, 4);
    c.pending_index = index;
    c.pending_bit = DenseBitIndex::halfWordBitOf(index);
    c.pending = go;
  }
};

}  // namespace rangemap::detail

#endif
