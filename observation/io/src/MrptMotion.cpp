#include "MrptMotion.h"

#include "MrptPosePdf.h"

#include <cstdint>

#include <string>

namespace rangemap::io::detail {
namespace {

/// The velocity and encoder fields of CActionRobotMovement2D (mrpt-reference-2 §14.2 rows 7–10).
void skipMovementExtras(MrptArchive& ar, const ObjectHeader& h) {
  if (h.version == 0) return;
  const bool velocities = ar.readBool("hasVelocities");
  if (h.version >= 7) {
    if (velocities) ar.skipBytes(3 * 8, "velocity twist");
  } else {
    ar.skipBytes(2 * 4, "velocities");
  }
  const bool encoders = ar.readBool("hasEncodersInfo");
  if (h.version < 7 || encoders) ar.skipBytes(2 * 4, "encoder ticks");
}

/// The motion-model parameters stored with a raw odometry increment, by version.
void skipMotionModel(MrptArchive& ar, const ObjectHeader& h) {
  if (h.version == 2) {
    ar.skipBytes(44, "motion model options");
    return;
  }
  ar.read<std::int32_t>("motion model");
  ar.skipBytes(h.version == 3 ? 5 * 4 : 6 * 4, "Gaussian motion model");
  ar.read<std::int32_t>("particle count");
  ar.skipBytes(4 * 4, "Thrun motion model");
  if (h.version >= 5) ar.skipBytes(2 * 4, "additional std");
}

}  // namespace

Pose3D readRobotMovement2D(MrptArchive& ar, const ObjectHeader& h) {
  if (h.version > 7) ar.failUnsupportedVersion(h);
  Pose3D increment;
  if (h.version <= 1) {
    increment = readPosePdfMean(ar);
    ar.read<std::int32_t>("estimation method");
  } else {
    const bool odometry = ar.read<std::int32_t>("estimation method") == 0;
    if (odometry) {
      increment = readPose2D(ar);
      skipMotionModel(ar, h);
    } else {
      increment = readPosePdfMean(ar);
    }
  }
  skipMovementExtras(ar, h);
  if (h.version >= 6) ar.read<std::uint64_t>("timestamp");
  return increment;
}

Pose3D readRobotMovement3D(MrptArchive& ar, const ObjectHeader& h) {
  if (h.version > 1) ar.failUnsupportedVersion(h);
  ar.read<std::uint32_t>("estimation method");
  const Pose3D increment = readPosePdfMean(ar);
  for (const char* what : {"hasVelocities", "velocities"}) {
    const std::uint64_t at = ar.offset();
    const auto n = ar.read<std::uint32_t>(what);
    if (n > 64) ar.fail(std::string("CActionRobotMovement3D: ") + what + " size " + std::to_string(n) + " is not plausible", at);
    ar.skipBytes(std::string(what) == "velocities" ? std::uint64_t(n) * 4 : n, what);
  }
  if (h.version >= 1) ar.read<std::uint64_t>("timestamp");
  return increment;
}

Pose3D readOdometry(MrptArchive& ar, const ObjectHeader& h) {
  if (h.version > 2) ar.failUnsupportedVersion(h);
  const Pose3D odometry = readPose2D(ar);
  ar.readString("sensorLabel", 4096);
  ar.read<std::uint64_t>("timestamp");
  if (h.version >= 1) {
    const bool encoders = ar.readBool("hasEncodersInfo");
    if (encoders || h.version < 2) ar.skipBytes(2 * 4, "encoder ticks");
    const bool velocities = ar.readBool("hasVelocities");
    if (h.version < 2) {
      ar.skipBytes(2 * 4, "velocities");
    } else if (velocities) {
      ar.skipBytes(3 * 8, "velocity twist");
    }
  }
  return odometry;
}

}  // namespace rangemap::io::detail
