#pragma once

#include <Eigen/Core>

namespace rangemap {

/// A range or depth image in float metres, row-major: rangeImage(row, column). A value ≤ 0, NaN
/// or ±inf means "no return" and is never projected.
using RangeImage = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// The decimal a float rangeUnits stands for (0.001f → 0.001, 0.0002f → 0.0002): its shortest
/// round-trip spelling. Integer range values scaled by it are within a double's rounding of
/// count × unit, where scaling by the float itself (0.0010000000475) is off by up to 2.4e-7 m
/// at a few metres.
double decimalRangeUnits(float range_units);

}  // namespace rangemap
