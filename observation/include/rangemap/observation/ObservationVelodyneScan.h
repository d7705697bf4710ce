#pragma once

#include <rangemap/core/Pose3D.h>
#include <rangemap/core/Timestamp.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <array>
#include <cfloat>
#include <cstdint>
#include <string>
#include <vector>

namespace rangemap {

/// One Velodyne data packet, the UDP payload verbatim (1206 bytes: 12 firing blocks of a header,
/// an azimuth and 32 returns, then a GPS time, the return mode and the product ID).
struct VelodyneRawPacket {
  static constexpr std::size_t kBytes = 1206;
  std::array<std::uint8_t, kBytes> bytes{};
};

/// One laser's calibration, as MRPT stores it (mrpt-reference-2 §11.4): angles in radians for
/// the sines and cosines, offsets in metres. Only the vertical angle's sine and cosine, the
/// distance correction and the two offsets reach the points.
struct VelodyneLaserCalibration {
  double azimuthCorrection = 0, verticalCorrection = 0, distanceCorrection = 0;
  double verticalOffsetCorrection = 0, horizontalOffsetCorrection = 0;
  double sinVertCorrection = 0, cosVertCorrection = 1, sinVertOffsetCorrection = 0, cosVertOffsetCorrection = 1;
};

/// How packets become points (MRPT's TGeneratePointCloudParameters, without its ROI and
/// isolated-point filters).
struct VelodynePointCloudOptions {
  double minAzimuth_deg = 0.0, maxAzimuth_deg = 360.0;
  float minDistance = 1.0f, maxDistance = FLT_MAX;
  bool dualKeepStrongest = true, dualKeepLast = true;
  /// Every return of every block. MRPT reads only the first 16 of each block's 32 return slots
  /// (on a VLP-16 it drops the second firing sequence, about half the returns); false gives
  /// MRPT's points exactly.
  bool every_return = true;
};

/// Sensor-frame points of a Velodyne scan, with the return's reflectivity and laser id.
struct VelodynePoints {
  std::vector<float> x, y, z;
  std::vector<std::uint8_t> intensity;
  std::vector<std::int16_t> laser_id;
  std::size_t size() const { return x.size(); }
};

/// One revolution (or part) of a Velodyne LiDAR as raw packets plus per-laser calibration,
/// modelled on MRPT's CObservationVelodyneScan (mrpt-reference-2 §11). Points are made from
/// the packets with MRPT's geometry (its firing-time azimuth interpolation, f32 arithmetic and
/// 35999-step angle table), for VLP-16 (16 calibration records), HDL-32 (32) and HDL-64 (64).
/// Frames: MRPT's (+X forward, +Y left, +Z up); a point reaches a map as
/// robotPose ⊕ sensorPose ⊕ p.
class ObservationVelodyneScan {
 public:
  TTimeStamp timestamp = 0;
  std::string sensorLabel;
  double minRange = 1.0, maxRange = 130.0;  ///< metres
  Pose3D sensorPose;
  std::vector<VelodyneRawPacket> scan_packets;
  std::vector<VelodyneLaserCalibration> calibration;
  bool has_satellite_timestamp = false;
  /// Points stored with the observation (usually none); toRangeScan3D takes them when present.
  VelodynePoints point_cloud;

  /// The packets' returns as sensor-frame points, in packet, block and slot order. Throws
  /// std::invalid_argument when there are packets but not 16, 32 or 64 calibration records.
  VelodynePoints generatePointCloud(const VelodynePointCloudOptions& options = {}) const;

  /// The scan as a 3D range scan of sensor-frame points (point_cloud, or generated with
  /// `options` when empty); intensity to points3D_intensity, the other fields carried over.
  Observation3DRangeScan toRangeScan3D(const VelodynePointCloudOptions& options = {}) const;
};

}  // namespace rangemap
