#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace rangemap::detail {

/// A set of voxel coordinates inside a known box, one bit per voxel, laid out block by block:
/// each 8×8×8 block of the grid owns 8 consecutive 64-bit words, in the same local order as a
/// VoxelMap block (x fastest). Applying a scan's updates then costs one map lookup per block
/// instead of one per voxel, and blocks can be updated in parallel. Many threads may insert at
/// once (relaxed atomic OR). Iteration order is fixed (blocks in raster order, then voxels), so
/// results do not depend on the thread count.
class BlockBitSet {
 public:
  static constexpr int kBits = 3;
  static constexpr int kWordsPerBlock = (1 << (3 * kBits)) / 64;

  BlockBitSet(const Eigen::Vector3i& min, const Eigen::Vector3i& max)
      : block_min_(shiftDown(min)),
        block_dims_((shiftDown(max) - block_min_).array() + 1),
        voxel_min_(block_min_ * (1 << kBits)),
        voxel_end_(voxel_min_ + block_dims_ * (1 << kBits)),
        words_(blockCount() * kWordsPerBlock) {}

  /// How many voxels a set over this box would hold (its box rounded out to whole blocks).
  static std::size_t volume(const Eigen::Vector3i& min, const Eigen::Vector3i& max) {
    const Eigen::Vector3i d = (shiftDown(max) - shiftDown(min)).array() + 1;
    return std::size_t(d.x()) * std::size_t(d.y()) * std::size_t(d.z()) << (3 * kBits);
  }

  bool contains(const Eigen::Vector3i& v) const {
    return (v.array() >= voxel_min_.array()).all() && (v.array() < voxel_end_.array()).all();
  }

  /// Thread-safe. v must be inside the box.
  void insert(const Eigen::Vector3i& v) {
    const std::size_t i = index(v);
    std::atomic_ref<std::uint64_t> word(words_[i >> 6]);
    const std::uint64_t bit = std::uint64_t{1} << (i & 63);
    if ((word.load(std::memory_order_relaxed) & bit) == 0) word.fetch_or(bit, std::memory_order_relaxed);
  }

  bool test(const Eigen::Vector3i& v) const {
    const std::size_t i = index(v);
    return (words_[i >> 6] >> (i & 63)) & 1u;
  }

  /// this ∖ other (both over the same box).
  void subtract(const BlockBitSet& other) {
    for (std::size_t w = 0; w < words_.size(); ++w) words_[w] &= ~other.words_[w];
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
  const std::uint64_t* blockWords(std::size_t b) const { return words_.data() + b * kWordsPerBlock; }
  bool blockEmpty(std::size_t b) const {
    std::uint64_t any = 0;
    for (int w = 0; w < kWordsPerBlock; ++w) any |= words_[b * kWordsPerBlock + std::size_t(w)];
    return any == 0;
  }

  template <class Visit>
  void forEach(Visit&& visit) const {
    for (std::size_t w = 0; w < words_.size(); ++w) {
      std::uint64_t bits = words_[w];
      while (bits) {
        const std::size_t i = (w << 6) + static_cast<std::size_t>(__builtin_ctzll(bits));
        bits &= bits - 1;
        visit(at(i));
      }
    }
  }

  std::size_t count() const {
    std::size_t n = 0;
    for (std::uint64_t w : words_) n += static_cast<std::size_t>(__builtin_popcountll(w));
    return n;
  }

  /// The voxel offset inside its block of local bit i, and back (x fastest).
  static Eigen::Vector3i localVoxel(int i) {
    constexpr int m = (1 << kBits) - 1;
    return {i & m, (i >> kBits) & m, i >> (2 * kBits)};
  }

 private:
  static Eigen::Vector3i shiftDown(const Eigen::Vector3i& v) {
    return {v.x() >> kBits, v.y() >> kBits, v.z() >> kBits};
  }

  std::size_t index(const Eigen::Vector3i& v) const {
    constexpr int m = (1 << kBits) - 1;
    const Eigen::Vector3i b = shiftDown(v) - block_min_;
    const std::size_t block =
        (std::size_t(b.z()) * std::size_t(block_dims_.y()) + std::size_t(b.y())) * std::size_t(block_dims_.x()) +
        std::size_t(b.x());
    const int local = (v.x() & m) | ((v.y() & m) << kBits) | ((v.z() & m) << (2 * kBits));
    return (block << (3 * kBits)) | std::size_t(local);
  }
  Eigen::Vector3i at(std::size_t i) const {
    return blockCoordinates(i >> (3 * kBits)) * (1 << kBits) + localVoxel(int(i & ((1u << (3 * kBits)) - 1)));
  }

  Eigen::Vector3i block_min_, block_dims_, voxel_min_, voxel_end_;
  std::vector<std::uint64_t> words_;
};

}  // namespace rangemap::detail
