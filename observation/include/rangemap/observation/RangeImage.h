#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace rangemap {

/// A range or depth image in float metres, row-major: rangeImage(row, column). A value ≤ 0, NaN
/// or ±inf means "no return" and is never projected.
using RangeImage = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A point colour, 8 bits per channel, in R, G, B order.
struct RGB8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const RGB8&, const RGB8&) = default;
};

/// Timestamps as MRPT stores them: 100-ns ticks since 1601-01-01 00:00 UTC; 0 means "invalid".
using TTimeStamp = std::uint64_t;

/// Converts Unix time in seconds to a TTimeStamp (rounded to the nearest tick).
TTimeStamp timestampFromUnixSeconds(double unix_seconds);
/// Converts a TTimeStamp to Unix time in seconds.
double timestampToUnixSeconds(TTimeStamp t);

}  // namespace rangemap
