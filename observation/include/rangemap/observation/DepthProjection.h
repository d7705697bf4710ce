#pragma once

#include <rangemap/observation/RangeImage.h>
#include <rangemap/core/TCamera.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

namespace rangemap {

/// The ray through pixel (row r, column c) in the sensor frame (+X forward, +Y left, +Z up),
/// scaled so that the 3D point of a range value D is D·k:
/// - range_is_depth (Kinect-like, D along +X): k = (1, −xn, −yn);
/// - otherwise (D is the Euclidean range): k = (1, −xn, −yn) / |(1, −xn, −yn)|;
/// with (xn, yn) = ((c − cx)/fx, (r − cy)/fy), first undistorted when the camera has plumb-bob
/// distortion. Without distortion −xn and −yn are computed in float as MRPT does (clouds match
/// MRPT's to one float ulp); with it, in double. The LUT stores exactly these values, so projections
/// with and without it are bit-identical.
Eigen::Vector3f pixelDirection(const TCamera& cam, int r, int c, bool range_is_depth);

/// The same ray with every step in double precision, for end points that must be rounded to
/// float only once (ScanFields::exact_points).
Eigen::Vector3d pixelDirectionInDouble(const TCamera& cam, int r, int c, bool range_is_depth);

/// Per-pixel ray directions (pixelDirection) of one camera and image size: three float planes in
/// row-major pixel order or, in depth mode without distortion, where kx is 1, ky depends on the
/// column only and kz on the row only, one value per column and one per row (a 640×480 table is
/// then 4.5 kB instead of 3.7 MB). Immutable once built, so any number of threads may read one.
class ProjectionLUT {
 public:
  ProjectionLUT(const TCamera& cam, int width, int height, bool range_is_depth);

  /// The LUT of (camera, image size, range mode) from a process-wide cache. The key covers every
  /// field that changes a direction (fx, fy, cx, cy, distortion, width, height, range mode), so
  /// threads projecting with different cameras at once each get their own correct table. The
  /// returned pointer stays valid however the cache is flushed. Thread-safe.
  static std::shared_ptr<const ProjectionLUT> get(const TCamera& cam, int width, int height,
                                                  bool range_is_depth);
  /// Empties the cache (for tests and benchmarks). Thread-safe.
  static void clearCache();
  /// Number of tables in the cache. Thread-safe.
  static std::size_t cacheSize();

  int width() const { return width_; }
  int height() const { return height_; }
  /// The direction of pixel (row r, column c), whichever form the table has.
  Eigen::Vector3f direction(int r, int c) const;
  /// The planes; null in the separable form.
  const float* kx() const { return kx_.data(); }
  const float* ky() const { return ky_.data(); }
  const float* kz() const { return kz_.data(); }
  /// True when every kx is exactly 1 (depth mode), so kernels may skip that plane.
  bool unitX() const { return unit_x_; }
  /// True for the separable form (depth mode without distortion): kyColumn()/kzRow() hold the
  /// directions, so kernels read 8 bytes less per pixel.
  bool separable() const { return !ky_col_.empty(); }
  const float* kyColumn() const { return ky_col_.data(); }
  const float* kzRow() const { return kz_row_.data(); }

 private:
  int width_, height_;
  bool unit_x_ = false;
  std::vector<float> kx_, ky_, kz_;
  std::vector<float> ky_col_, kz_row_;
};

/// Destination of a projection: arrays with room for width·height points, either three planes
/// (x, y, z) or, when `xyz` is set, one interleaved array of x y z triples (e.g. the storage of
/// a std::vector<Eigen::Vector3f>; the planes are then not written). `col`/`row` may be null
/// when pixel indices are not wanted.
struct PointArrays {
  float* x = nullptr;
  float* y = nullptr;
  float* z = nullptr;
  std::uint16_t* col = nullptr;
  std::uint16_t* row = nullptr;
  float* xyz = nullptr;
};

/// Projects every valid pixel of `range` (D > 0 and finite) to 3D, in row-major pixel order,
/// compacted (invalid pixels leave no gap), and returns the number of points written.
/// With `T`, points are transformed (p' = R·p + t) on the way out, e.g. sensor → world.
/// Throws std::invalid_argument if the camera is not valid (fx, fy non-zero, all finite), uses an
/// unsupported distortion model, or the image is larger than 65535 pixels a side.
/// Thread-safe (the LUT cache is shared safely). Sixteen pixels a step where the kernel level
/// (rangemap/core/KernelLevel.h) allows AVX-512, with bit-identical results.
std::size_t projectRangeImage(const RangeImage& range, const TCamera& cam, bool range_is_depth,
                              bool use_lut, const PointArrays& out,
                              const Eigen::Isometry3f* T = nullptr);

/// The same for rows [row_begin, row_end) of `range` only, through `lut`, the whole image's table
/// (ProjectionLUT::get, looked up once for all the bands): its points first in `out`, pixel rows
/// numbered in the whole image. For a caller that works on each band of rows while its points
/// are in cache. Rows are clamped to the image; throws std::invalid_argument if the table is not
/// of the image's size.
std::size_t projectRangeImageRows(const RangeImage& range, const ProjectionLUT& lut, int row_begin, int row_end,
                                  const PointArrays& out, const Eigen::Isometry3f* T = nullptr);

/// Throws std::invalid_argument unless `cam` can project an image of width × height.
void checkProjectable(const TCamera& cam, Eigen::Index width, Eigen::Index height);

}  // namespace rangemap
