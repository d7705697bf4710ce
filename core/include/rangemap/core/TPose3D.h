#pragma once

namespace rangemap {

/// A plain 6D pose value: translation in metres and MRPT's yaw-pitch-roll angles in radians
/// (R = Rz(yaw)·Ry(pitch)·Rx(roll)). The counterpart of mrpt::math::TPose3D, used by the
/// getSensorPose/setSensorPose overloads; convert to Pose3D for any arithmetic.
struct TPose3D {
  double x = 0, y = 0, z = 0;
  double yaw = 0, pitch = 0, roll = 0;

  friend bool operator==(const TPose3D&, const TPose3D&) = default;
};

}  // namespace rangemap
