#pragma once

#include <Eigen/Core>

namespace rangemap {

/// A range or depth image in float metres, row-major: rangeImage(row, column). A value ≤ 0, NaN
/// or ±inf means "no return" and is never projected.
using RangeImage = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace rangemap
