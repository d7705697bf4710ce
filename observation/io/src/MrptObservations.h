#pragma once

#include "MrptArchive.h"

#include <rangemap/observation/Observation2DRangeScan.h>
#include <rangemap/observation/Observation3DRangeScan.h>
#include <rangemap/observation/ObservationRotatingScan.h>
#include <rangemap/observation/ObservationVelodyneScan.h>
#include <rangemap/observation/io/RawlogReader.h>

#include <memory>
#include <optional>
#include <string>

namespace rangemap::io::detail {

/// CObservation2DRangeScan v0–v7 (the payload after the header; MrptObservations.cpp).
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
