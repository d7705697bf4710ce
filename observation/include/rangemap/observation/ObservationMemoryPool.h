#pragma once

#include <rangemap/observation/RangeImage.h>

#include <cstdint>
#include <optional>
#include <vector>

namespace rangemap::detail {

/// The buffers of one observation's point cloud, moved in and out of the pool together.
struct PointBuffers {
  std::vector<float> x, y, z;
  std::vector<std::uint16_t> idx_x, idx_y;
  std::size_t capacity() const { return x.capacity(); }
};

/// A small process-wide pool of large point and range-image buffers, so that a stream of
/// observations of one sensor reuses memory (and its already-faulted pages) instead of
/// allocating and zeroing a fresh megabyte-sized block per frame. Bounded in entries.
/// Thread-safe.
class ObservationMemoryPool {
 public:
  static ObservationMemoryPool& instance();

  /// Buffers with capacity ≥ n (the smallest such), if the pool has any.
  std::optional<PointBuffers> takePoints(std::size_t n);
  void givePoints(PointBuffers&& buffers) noexcept;
  /// A range image with exactly rows·cols elements, if the pool has one.
  std::optional<RangeImage> takeRangeImage(Eigen::Index rows, Eigen::Index cols);
  void giveRangeImage(RangeImage&& image) noexcept;

  /// Turns pooling on or off (off: take* return nothing, give* drop). For benchmarks.
  static void setEnabled(bool enabled);
  static bool enabled();
};

}  // namespace rangemap::detail
