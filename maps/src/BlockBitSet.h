#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include <Eigen/Core>

#include <rangemap/core/KernelLevel.h>

namespace rangemap::detail {

/// A set of voxel coordinates inside a known box, one bit per voxel, laid out block by block:
/// each 8×8×8 block of the grid owns 8 consecutive 64-bit words, in the same local order as a
/// VoxelMap block (x fastest). Applying a scan's updates then costs one map lookup per block
/// instead of one per voxel, and blocks can be updated in parallel. Many threads may insert at
/// once (relaxed atomic OR). Iteration order is fixed (blocks in raster order, then voxels), so
/// results do not depend on the thread count.
///
/// A small box holds all its blocks. A large one (a LiDAR scan's box of hundreds of millions of
/// voxels, mostly never crossed) holds a 4-byte slot per block and allocates a block's words the
/// first time a voxel in it is inserted.
class BlockBitSet {
 public:
  static constexpr int kBits = 3;
  static constexpr int kWordsPerBlock = (1 << (3 * kBits)) / 64;
  /// Up to this many voxels every block is allocated up front (8 MB of bits).
  static constexpr std::size_t kMaxDenseVoxels = std::size_t{1} << 26;
  /// Up to this many blocks a set can be built at all (a 64 MB slot table).
  static constexpr std::size_t kMaxBlocks = std::size_t{1} << 24;

  BlockBitSet(const Eigen::Vector3i& min, const Eigen::Vector3i& max)
      : block_min_(shiftDown(min)),
        block_dims_((shiftDown(max) - block_min_).array() + 1),
        voxel_min_(block_min_ * (1 << kBits)),
        voxel_end_(voxel_min_ + block_dims_ * (1 << kBits)),
        dense_(volume(min, max) <= kMaxDenseVoxels) {
    if (dense_) {
      words_.assign(blockCount() * kWordsPerBlock, 0);
    } else {
      slots_ = std::make_unique<std::atomic<std::uint32_t>[]>(blockCount());
      for (std::size_t b = 0; b < blockCount(); ++b) slots_[b].store(0, std::memory_order_relaxed);
      chunks_ = std::make_unique<std::atomic<std::uint64_t*>[]>(blockCount() / kChunkBlocks + 1);
      for (std::size_t c = 0; c <= blockCount() / kChunkBlocks; ++c) chunks_[c].store(nullptr, std::memory_order_relaxed);
    }
  }

  /// How many voxels a set over this box would hold (its box rounded out to whole blocks).
  static std::size_t volume(const Eigen::Vector3i& min, const Eigen::Vector3i& max) {
    return blocks(min, max) << (3 * kBits);
  }
  /// Whether a set over this box can be built.
  static bool fits(const Eigen::Vector3i& min, const Eigen::Vector3i& max) { return blocks(min, max) <= kMaxBlocks; }

  /// The box of voxels this set covers (its box rounded out to whole blocks): a set built over
  /// it has the same blocks.
  Eigen::Vector3i voxelMin() const { return voxel_min_; }
  Eigen::Vector3i voxelMax() const { return voxel_end_.array() - 1; }

  bool contains(const Eigen::Vector3i& v) const {
    return (v.array() >= voxel_min_.array()).all() && (v.array() < voxel_end_.array()).all();
  }

  /// Thread-safe. v must be inside the box.
  void insert(const Eigen::Vector3i& v) {
    const std::size_t b = blockIndex(v);
    const int i = localIndex(v);
    std::uint64_t* words = dense_ ? words_.data() + b * kWordsPerBlock : sparseBlock(b);
    orBits(words + (i >> 6), std::uint64_t{1} << (i & 63));
  }
  /// insert for a set only the calling thread writes: a plain OR.
  void insertExclusive(const Eigen::Vector3i& v) { *wordOf(wordsFor(v), v) |= bitOf(v); }

  /// Thread-safe. The words of the block holding v (inside the box), allocated when missing:
  /// for walkers that insert many voxels of one block in a row (wordOf, bitOf, orBits).
  std::uint64_t* wordsFor(const Eigen::Vector3i& v) { return mutableBlockWords(blockIndex(v)); }
  /// The word of a block's words (from wordsFor) that holds v's bit, and that bit.
  static std::uint64_t* wordOf(std::uint64_t* block_words, const Eigen::Vector3i& v) { return block_words + (localIndex(v) >> 6); }
  static std::uint64_t bitOf(const Eigen::Vector3i& v) { return std::uint64_t{1} << (localIndex(v) & 63); }
  /// Thread-safe: sets bits in a word of a set's (from wordOf), with no atomic write when all are set.
  static void orBits(std::uint64_t* word, std::uint64_t bits) {
    std::atomic_ref<std::uint64_t> ref(*word);
    if ((ref.load(std::memory_order_relaxed) & bits) != bits) ref.fetch_or(bits, std::memory_order_relaxed);
  }
  /// Block coordinates (voxel index >> 3) of a voxel.
  static Eigen::Vector3i blockOfVoxel(const Eigen::Vector3i& v) { return shiftDown(v); }

  /// For vector kernels, in the all-blocks layout only: the words (block b's at 8·b), the first
  /// block's grid coordinates and the box size in blocks; bit i is block i >> 9, local i & 511.
  bool dense() const { return dense_; }
  const std::uint64_t* denseWords() const { return words_.data(); }
  const Eigen::Vector3i& blockMin() const { return block_min_; }
  const Eigen::Vector3i& blockDims() const { return block_dims_; }
  /// The number of v's bit (v inside the box) in the all-blocks numbering, in either layout: its
  /// block's index times 512 plus its place in the block, as the vector kernels number bits.
  std::size_t bitNumber(const Eigen::Vector3i& v) const {
    return blockIndex(v) * std::size_t(kWordsPerBlock * 64) + std::size_t(localIndex(v));
  }
  /// Thread-safe, all-blocks layout only. Sets bit i.
  void insertDenseBit(std::size_t i) { orDenseWord(i >> 6, std::uint64_t{1} << (i & 63)); }
  /// Thread-safe, in the all-blocks layout: sets bits of word w, with no atomic write when all are set.
  void orDenseWord(std::size_t w, std::uint64_t bits) { orBits(words_.data() + w, bits); }

  /// For vector kernels, in either layout: sets bits of word w of the all-blocks numbering (word
  /// w & 7 of block w >> 3), allocating the block in the sparse layout. Thread-safe, with no
  /// atomic write when all are set; the Exclusive one for a set only the calling thread writes.
  void orIndexedWord(std::size_t w, std::uint64_t bits) {
    orBits(mutableBlockWords(w / kWordsPerBlock) + w % kWordsPerBlock, bits);
  }
  void orIndexedWordExclusive(std::size_t w, std::uint64_t bits) {
    mutableBlockWords(w / kWordsPerBlock)[w % kWordsPerBlock] |= bits;
  }

  /// insertDenseBit for a set only the calling thread writes: a plain OR (an atomic one is a full
  /// barrier on x86, which stalls a walker's loads in flight).
  void insertDenseBitExclusive(std::size_t i) { orDenseWordExclusive(i >> 6, std::uint64_t{1} << (i & 63)); }
  void orDenseWordExclusive(std::size_t w, std::uint64_t bits) { words_[w] |= bits; }
  /// Number of words in the all-blocks layout (0 otherwise).
  std::size_t denseWordCount() const { return words_.size(); }
  /// this ∪ other over blocks [begin, end), in either layout (both sets over the same box): the
  /// blocks other has, allocated here where missing. Thread-safe for disjoint block ranges.
  void uniteBlocks(const BlockBitSet& other, std::size_t begin, std::size_t end) {
    for (std::size_t b = begin; b < end; ++b) {
      if (!other.dense_ && other.slots_[b].load(std::memory_order_relaxed) == 0) continue;
      const std::uint64_t* theirs = other.blockWords(b);
      std::uint64_t any = 0;
      for (int w = 0; w < kWordsPerBlock; ++w) any |= theirs[w];
      if (any == 0) continue;
      std::uint64_t* mine = mutableBlockWords(b);
      for (int w = 0; w < kWordsPerBlock; ++w) mine[w] |= theirs[w];
    }
  }

  bool test(const Eigen::Vector3i& v) const {
    const int i = localIndex(v);
    return (blockWords(blockIndex(v))[i >> 6] >> (i & 63)) & 1u;
  }

  /// this ∖ other (both over the same box). Not thread-safe.
  void subtract(const BlockBitSet& other) {
    for (std::size_t b = 0; b < blockCount(); ++b) {
      if (!dense_ && slots_[b].load(std::memory_order_relaxed) == 0) continue;  // nothing to remove
      std::uint64_t* mine = mutableBlockWords(b);
      const std::uint64_t* theirs = other.blockWords(b);
      for (int w = 0; w < kWordsPerBlock; ++w) mine[w] &= ~theirs[w];
    }
  }

  std::size_t blockCount() const {
    return std::size_t(block_dims_.x()) * std::size_t(block_dims_.y()) * std::size_t(block_dims_.z());
  }
  /// The grid coordinates (voxel index >> 3) of block b of this set.
  Eigen::Vector3i blockCoordinates(std::size_t b) const {
    const auto dx = std::size_t(block_dims_.x()), dy = std::size_t(block_dims_.y());
    return block_min_ + Eigen::Vector3i(int(b % dx), int((b / dx) % dy), int(b / (dx * dy)));
  }
  /// The kWordsPerBlock words of block b; bit j of word w is local voxel 64·w + j.
  const std::uint64_t* blockWords(std::size_t b) const {
    if (dense_) return words_.data() + b * kWordsPerBlock;
    const std::uint32_t slot = slots_[b].load(std::memory_order_acquire);
    return slot == 0 || slot == kBusy ? kEmptyBlock.data() : slotWords(slot);
  }
  bool blockEmpty(std::size_t b) const {
    const std::uint64_t* words = blockWords(b);
    std::uint64_t any = 0;
    for (int w = 0; w < kWordsPerBlock; ++w) any |= words[w];
    return any == 0;
  }

  template <class Visit>
  void forEach(Visit&& visit) const {
    for (std::size_t b = 0; b < blockCount(); ++b) {
      const std::uint64_t* words = blockWords(b);
      const Eigen::Vector3i base = blockCoordinates(b) * (1 << kBits);
      for (int w = 0; w < kWordsPerBlock; ++w) {
        for (std::uint64_t bits = words[w]; bits; bits &= bits - 1) {
          visit(Eigen::Vector3i(base + localVoxel(64 * w + __builtin_ctzll(bits))));
        }
      }
    }
  }

  std::size_t count() const {
    const bool instruction = popcountInstruction();
    if (dense_) return popcount(words_.data(), words_.size(), instruction);
    std::size_t n = 0;
    for (std::size_t b = 0; b < blockCount(); ++b) n += popcount(blockWords(b), kWordsPerBlock, instruction);
    return n;
  }

  /// The voxel offset inside its block of local bit i (x fastest), and back: the layout of a
  /// VoxelMap block too.
  static Eigen::Vector3i localVoxel(int i) {
    constexpr int m = (1 << kBits) - 1;
    return {i & m, (i >> kBits) & m, i >> (2 * kBits)};
  }
  static int localIndex(const Eigen::Vector3i& v) {
    constexpr int m = (1 << kBits) - 1;
    return (v.x() & m) | ((v.y() & m) << kBits) | ((v.z() & m) << (2 * kBits));
  }

 private:
  static constexpr std::size_t kChunkBlocks = 4096;  // blocks allocated together in sparse mode
  static constexpr std::uint32_t kBusy = ~std::uint32_t{0};  // a slot being allocated
  static constexpr std::array<std::uint64_t, kWordsPerBlock> kEmptyBlock{};

  /// Whether to count with the POPCNT instruction (the baseline x86-64 build would call
  /// libgcc's table-driven __popcountdi2 for every word).
  static bool popcountInstruction() { return kernelsMayUse(KernelLevel::avx2); }

  /// Set bits in n words.
  static std::size_t popcount(const std::uint64_t* words, std::size_t n, bool instruction) {
#if defined(__x86_64__) && defined(__GNUC__)
    if (instruction) return popcountWithInstruction(words, n);
#else
    (void)instruction;
#endif
    std::size_t bits = 0;
    for (std::size_t i = 0; i < n; ++i) bits += static_cast<std::size_t>(__builtin_popcountll(words[i]));
    return bits;
  }
#if defined(__x86_64__) && defined(__GNUC__)
  [[gnu::target("popcnt")]] static std::size_t popcountWithInstruction(const std::uint64_t* words, std::size_t n) {
    std::size_t bits = 0;
    for (std::size_t i = 0; i < n; ++i) bits += static_cast<std::size_t>(__builtin_popcountll(words[i]));
    return bits;
  }
#endif

  static Eigen::Vector3i shiftDown(const Eigen::Vector3i& v) {
    return {v.x() >> kBits, v.y() >> kBits, v.z() >> kBits};
  }
  static std::size_t blocks(const Eigen::Vector3i& min, const Eigen::Vector3i& max) {
    const Eigen::Vector3i d = (shiftDown(max) - shiftDown(min)).array() + 1;
    return std::size_t(d.x()) * std::size_t(d.y()) * std::size_t(d.z());
  }

  std::size_t blockIndex(const Eigen::Vector3i& v) const {
    const Eigen::Vector3i b = shiftDown(v) - block_min_;
    return (std::size_t(b.z()) * std::size_t(block_dims_.y()) + std::size_t(b.y())) * std::size_t(block_dims_.x()) +
           std::size_t(b.x());
  }
  std::uint64_t* slotWords(std::uint32_t slot) const {
    const std::size_t s = slot - 1;
    return chunks_[s / kChunkBlocks].load(std::memory_order_acquire) + (s % kChunkBlocks) * kWordsPerBlock;
  }
  std::uint64_t* mutableBlockWords(std::size_t b) {
    return dense_ ? words_.data() + b * kWordsPerBlock : sparseBlock(b);
  }

  /// Block b's words in sparse mode, allocated (zeroed) by the first thread that needs them:
  /// it marks the block busy, takes the next slot and publishes it; others wait for that.
  std::uint64_t* sparseBlock(std::size_t b) {
    std::uint32_t slot = slots_[b].load(std::memory_order_acquire);
    while (slot == 0 || slot == kBusy) {
      if (slot == 0 && slots_[b].compare_exchange_weak(slot, kBusy, std::memory_order_acquire)) {
        const std::size_t s = next_slot_.fetch_add(1, std::memory_order_relaxed);  // < blockCount()
        const std::size_t chunk = s / kChunkBlocks;
        if (chunks_[chunk].load(std::memory_order_acquire) == nullptr) {
          const std::lock_guard<std::mutex> lock(chunk_mutex_);
          if (chunks_[chunk].load(std::memory_order_relaxed) == nullptr) {
            owned_.push_back(std::make_unique<std::uint64_t[]>(kChunkBlocks * kWordsPerBlock));
            chunks_[chunk].store(owned_.back().get(), std::memory_order_release);
          }
        }
        slot = static_cast<std::uint32_t>(s + 1);
        slots_[b].store(slot, std::memory_order_release);
        break;
      }
      slot = slots_[b].load(std::memory_order_acquire);
    }
    return slotWords(slot);
  }

  Eigen::Vector3i block_min_, block_dims_, voxel_min_, voxel_end_;
  bool dense_;
  std::vector<std::uint64_t> words_;  // dense mode
  // Sparse mode: per block 0 (none yet) or 1 + its slot in the chunks.
  std::unique_ptr<std::atomic<std::uint32_t>[]> slots_;
  std::unique_ptr<std::atomic<std::uint64_t*>[]> chunks_;
  std::atomic<std::size_t> next_slot_{0};
  std::mutex chunk_mutex_;
  std::vector<std::unique_ptr<std::uint64_t[]>> owned_;
};

}  // namespace rangemap::detail
