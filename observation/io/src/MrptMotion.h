#pragma once

#include "MrptArchive.h"

#include <rangemap/core/Pose3D.h>

namespace rangemap::io::detail {

/// The robot's motion an action holds, in the frame of the pose before it: the raw odometry
/// increment (emOdometry), otherwise its PDF's mean. The payload after the header, v0–v7.
Pose3D readRobotMovement2D(MrptArchive& ar, const ObjectHeader& h);
/// CActionRobotMovement3D v0–v1: the mean of its increment's PDF.
Pose3D readRobotMovement3D(MrptArchive& ar, const ObjectHeader& h);
/// CObservationOdometry v0–v2: the absolute odometry pose it reports.
Pose3D readOdometry(MrptArchive& ar, const ObjectHeader& h);

}  // namespace rangemap::io::detail
