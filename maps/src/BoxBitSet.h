#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace rangemap::detail {

/// A set of integer voxel coordinates inside a known box, one bit per voxel, that many threads
/// may insert into at once (relaxed atomic OR on 64-bit words). Iteration is in raster order
/// (x fastest), so the result does not depend on the thread count. It de-duplicates a scan's
/// free and occupied voxels in a few megabytes instead of a hash set of tens of millions.
class BoxBitSet {
 public:
  BoxBitSet(const Eigen::Vector3i& min, const Eigen::Vector3i& max)
      : min_(min), dims_((max - min).array() + 1), words_((volume(min, max) + 63) / 64) {}

  static std::size_t volume(const Eigen::Vector3i& min, const Eigen::Vector3i& max) {
    const Eigen::Vector3i d = (max - min).array() + 1;
    return std::size_t(d.x()) * std::size_t(d.y()) * std::size_t(d.z());
  }

  /// Whether a set over this box is small enough to build (2^28 bits = 32 MB).
  static bool fits(const Eigen::Vector3i& min, const Eigen::Vector3i& max) {
    return volume(min, max) <= (std::size_t{1} << 28);
  }

  bool contains(const Eigen::Vector3i& v) const {
    return ((v - min_).array() >= 0).all() && ((v - min_).array() < dims_.array()).all();
  }

  /// Thread-safe. v must be inside the box.
  void insert(const Eigen::Vector3i& v) { insertBit(index(v)); }

  /// The box's first voxel, its size per axis, and raw access to a bit (index: x fastest, then
  /// y, then z, from min) for kernels that compute indices themselves.
  const Eigen::Vector3i& min() const { return min_; }
  const Eigen::Vector3i& dims() const { return dims_; }
  /// The words, bit i of the set being bit i % 64 of word i / 64 (read by vector kernels).
  const std::uint64_t* words() const { return words_.data(); }
  /// Thread-safe. Sets bit i.
  void insertBit(std::size_t i) {
    std::atomic_ref<std::uint64_t> word(words_[i >> 6]);
    const std::uint64_t bit = std::uint64_t{1} << (i & 63);
    if ((word.load(std::memory_order_relaxed) & bit) == 0) word.fetch_or(bit, std::memory_order_relaxed);
  }

  bool test(const Eigen::Vector3i& v) const {
    const std::size_t i = index(v);
    return (words_[i >> 6] >> (i & 63)) & 1u;
  }

  /// this ∖ other (both over the same box).
  void subtract(const BoxBitSet& other) {
    for (std::size_t w = 0; w < words_.size(); ++w) words_[w] &= ~other.words_[w];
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

 private:
  std::size_t index(const Eigen::Vector3i& v) const {
    const Eigen::Vector3i d = v - min_;
    return (std::size_t(d.z()) * std::size_t(dims_.y()) + std::size_t(d.y())) * std::size_t(dims_.x()) +
           std::size_t(d.x());
  }
  Eigen::Vector3i at(std::size_t i) const {
    const auto dx = std::size_t(dims_.x()), dy = std::size_t(dims_.y());
    return min_ + Eigen::Vector3i(int(i % dx), int((i / dx) % dy), int(i / (dx * dy)));
  }

  Eigen::Vector3i min_;
  Eigen::Vector3i dims_;
  std::vector<std::uint64_t> words_;
};

}  // namespace rangemap::detail
