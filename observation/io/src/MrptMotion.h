#pragma once

#include "MrptArchive.h"

#include <rangemap/core/Pose3D.h>
#include <rangemap/observation/Observation2DRangeScan.h>
#include <rangemap/observation/ObservationRotatingScan.h>
#include <rangemap/observation/ObservationVelodyneScan.h>
#include <rangemap/observation/io/RawlogReader.h>

#include <memory>
#include <optional>

namespace rangemap::io::detail {

// Planar poses are returned as the 3D pose (x, y, 0, φ, 0, 0): composing those in SE(3) is
// composing them in SE(2) (mrpt-reference-2 §8.4, §14.3).

/// A framed CPose2D (v0 floats, v1 doubles).
Pose3D readPose2D(MrptArchive& ar);

/// The mean (mrpt-reference-2 §9.3) of a framed pose PDF of any class MRPT puts into simplemaps
/// and actions: CPose3DPDFGaussian/GaussianInf/Particles/SOG, CPosePDFGaussian/GaussianInf/
/// Particles/SOG, in every version MRPT has written.
Pose3D readPosePdfMean(MrptArchive& ar);

/// The robot's motion an action holds, in the frame of the pose before it: the raw odometry
/// increment (emOdometry), otherwise its PDF's mean. The payload after the header, v0–v7.
Pose3D readRobotMovement2D(MrptArchive& ar, const ObjectHeader& h);
/// CActionRobotMovement3D v0–v1: the mean of its increment's PDF.
Pose3D readRobotMovement3D(MrptArchive& ar, const ObjectHeader& h);
/// CObservationOdometry v0–v2: the absolute odometry pose it reports.
Pose3D readOdometry(MrptArchive& ar, const ObjectHeader& h);

/// CObservation2DRangeScan v0–v7 (the payload after the header).
std::shared_ptr<Observation2DRangeScan> readObservation2DPayload(MrptArchive& ar, const ObjectHeader& h);

/// CObservationVelodyneScan v0–v2 (the payload after the header; MrptVelodyne.cpp).
std::shared_ptr<ObservationVelodyneScan> readVelodynePayload(MrptArchive& ar, const ObjectHeader& h);

/// CObservationPointCloud v0 (the payload after the header; MrptPointCloud.cpp) as a 3D range
/// scan of its sensor-frame points: an embedded CSimplePointsMap (v8–v10), CPointsMapXYZI,
/// CColouredPointsMap (v8–v9), CWeightedPointsMap or CPointsMapXYZIRT, or an external file
/// (a framed points map, a KITTI .bin, a text matrix) resolved in `images_dir` and read now.
std::shared_ptr<Observation3DRangeScan> readPointCloudPayload(MrptArchive& ar, const ObjectHeader& h, const std::string& images_dir);

/// CObservationRotatingScan v0, either layout (the payload after the header;
/// MrptRotatingScan.cpp); a layout-B external file (binary or text) resolved in `images_dir`.
std::shared_ptr<ObservationRotatingScan> readRotatingScanPayload(MrptArchive& ar, const ObjectHeader& h, const std::string& images_dir);

/// An observation object maps take (CObservation3DRangeScan, CObservation2DRangeScan,
/// CObservationVelodyneScan, CObservationRotatingScan, CObservationPointCloud), read
/// with its end marker; nothing, having read nothing, for another class.
std::optional<RawlogObservation> readMapObservation(MrptArchive& ar, const ObjectHeader& h, const std::string& images_dir);

}  // namespace rangemap::io::detail
