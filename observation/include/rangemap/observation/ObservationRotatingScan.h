#pragma once

#include <rangemap/core/Pose3D.h>
#include <rangemap/core/Timestamp.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <cstdint>
#include <map>
#include <numbers>
#include <optional>
#include <string>

#include <Eigen/Core>

namespace rangemap {

/// A rotating scanner's sweep as an organised range image: one row per ring, one column per
/// firing. Modelled on MRPT's CObservationRotatingScan (mrpt-reference-2 §12), with its field
/// names. A range is `rangeImage(r, c) · rangeResolution` metres; 0 means no return.
///
/// The class stores no per-ring elevation, so a sweep projects to points only (a) from its
/// `organizedPoints` (sensor frame; MRPT ≥ 2.11.4 writes them) or (b) when it has one ring (a
/// planar scan, as MRPT's fromScan2D makes): column c then points at
/// θ_c = startAzimuth + c·azimuthSpan/columnCount, the inverse of fromScan2D. MRPT itself
/// (2.5.8) projects neither; rule (b) is not confirmed by MRPT code that projects.
class ObservationRotatingScan {
 public:
  using U16Image = Eigen::Matrix<std::uint16_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using U8Image = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using PointImage = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;  ///< row r·cols + c

  TTimeStamp timestamp = 0;
  std::string sensorLabel;
  std::uint16_t rowCount = 0, columnCount = 0;
  double rangeResolution = 0.01;  ///< metres per range unit
  double startAzimuth = -std::numbers::pi, azimuthSpan = 2 * std::numbers::pi;  ///< radians
  double sweepDuration = 0.0;  ///< seconds
  std::string lidarModel = "UNKNOWN_SCANNER";
  double minRange = 1.0, maxRange = 130.0;
  Pose3D sensorPose;
  TTimeStamp originalReceivedTimestamp = 0;
  bool has_satellite_timestamp = false;
  U16Image rangeImage;
  U8Image intensityImage;  ///< empty, or the range image's size
  std::map<std::string, U16Image> rangeOtherLayers;
  PointImage organizedPoints;  ///< empty, or rows·cols sensor-frame points

  /// Whether toRangeScan3D can place the returns: organised points, or a single ring.
  bool canProject() const;
  /// The returns as a 3D range scan of sensor-frame points (one per pixel, row-major; a pixel
  /// without a return becomes (0,0,0), which insertion counts as invalid), intensity carried
  /// over. Throws std::logic_error when !canProject().
  Observation3DRangeScan toRangeScan3D() const;
};

}  // namespace rangemap
