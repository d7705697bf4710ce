#pragma once

#include <cstddef>  // OcTreeKey.h is not self-contained
#include <cstdint>
#include <vector>
#include <octomap/OcTreeKey.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <vector>

namespace rangemap::detail {

/// A set of OctoMap keys inside a known key box, as one bit per voxel, that many threads may
/// insert into at once (atomic OR on 64-bit words). Iteration is in raster order (x fastest), so
/// the result is the same whatever the thread count. Used to de-duplicate a scan's free and
/// occupied voxels: a few megabytes of bits instead of a hash set of tens of millions of keys.
class KeyVoxelSet {
 public:
  KeyVoxelSet(const octomap::OcTreeKey& min, const octomap::OcTreeKey& max)
      : min_(min),
        dx_(std::size_t(max[0] - min[0]) + 1),
        dy_(std::size_t(max[1] - min[1]) + 1),
        dz_(std::size_t(max[2] - min[2]) + 1),
        words_((dx_ * dy_ * dz_ + 63) / 64) {}

  static std::size_t bitsFor(const octomap::OcTreeKey& min, const octomap::OcTreeKey& max) {
    return (std::size_t(max[0] - min[0]) + 1) * (std::size_t(max[1] - min[1]) + 1) *
           (std::size_t(max[2] - min[2]) + 1);
  }

  bool contains(const octomap::OcTreeKey& k) const {
    return k[0] >= min_[0] && k[1] >= min_[1] && k[2] >= min_[2] && std::size_t(k[0] - min_[0]) < dx_ &&
           std::size_t(k[1] - min_[1]) < dy_ && std::size_t(k[2] - min_[2]) < dz_;
  }

  /// Thread-safe. The key must be inside the box.
  void insert(const octomap::OcTreeKey& k) {
    const std::size_t i = index(k);
    std::atomic_ref<std::uint64_t> word(words_[i >> 6]);
    const std::uint64_t bit = std::uint64_t{1} << (i & 63);
    if ((word.load(std::memory_order_relaxed) & bit) == 0) word.fetch_or(bit, std::memory_order_relaxed);
  }

  bool test(const octomap::OcTreeKey& k) const {
    const std::size_t i = index(k);
    return (words_[i >> 6] >> (i & 63)) & 1u;
  }

  /// this ∖ other, word by word (both over the same box).
  void subtract(const KeyVoxelSet& other) {
    for (std::size_t w = 0; w < words_.size(); ++w) words_[w] &= ~other.words_[w];
  }

  template <class Visit>
  void forEach(Visit&& visit) const {
    for (std::size_t w = 0; w < words_.size(); ++w) {
      std::uint64_t bits = words_[w];
      while (bits) {
        const std::size_t i = (w << 6) + static_cast<std::size_t>(__builtin_ctzll(bits));
        bits &= bits - 1;
        visit(keyAt(i));
      }
    }
  }

  std::size_t count() const {
    std::size_t n = 0;
    for (std::uint64_t w : words_) n += static_cast<std::size_t>(__builtin_popcountll(w));
    return n;
  }

 private:
  std::size_t index(const octomap::OcTreeKey& k) const {
    return (std::size_t(k[2] - min_[2]) * dy_ + std::size_t(k[1] - min_[1])) * dx_ + std::size_t(k[0] - min_[0]);
  }
  octomap::OcTreeKey keyAt(std::size_t i) const {
    const std::size_t x = i % dx_, yz = i / dx_;
    return octomap::OcTreeKey(static_cast<octomap::key_type>(min_[0] + x),
                              static_cast<octomap::key_type>(min_[1] + yz % dy_),
                              static_cast<octomap::key_type>(min_[2] + yz / dy_));
  }

  octomap::OcTreeKey min_;
  std::size_t dx_, dy_, dz_;
  std::vector<std::uint64_t> words_;
};

}  // namespace rangemap::detail
