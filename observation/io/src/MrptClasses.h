#pragma once

#include "MrptArchive.h"

#include <rangemap/observation/Observation3DRangeScan.h>

#include <opencv2/core/mat.hpp>

namespace rangemap::io::detail {

/// A decoded CImage: pixels (grey, or colour in BGR order), or the name of an external file.
struct MrptImage {
  cv::Mat pixels;
  std::string external_file;
};

// Larger images than this (a side, or bytes) do not exist in practice; bigger headers are corrupt.
constexpr std::int64_t kMaxImageSide = 1 << 15;
constexpr std::uint64_t kMaxImageBytes = std::uint64_t{1} << 28;

/// Fails unless 0 ≤ v ≤ kMaxImageSide.
void checkSide(MrptArchive& ar, std::int64_t v, const char* what, std::uint64_t at);

/// Each reads one framed object of its class, header to end marker included.
Pose3D readPose3D(MrptArchive& ar);
Eigen::MatrixXd readMatrix(MrptArchive& ar, std::uint32_t max_elements);
TCamera readTCamera(MrptArchive& ar);
MrptImage readImage(MrptArchive& ar);

/// The payload of a CObservation3DRangeScan of `version` (after its header), with every default
/// an older version implies (mrpt-reference §2.2); `images_dir` is where external files live.
std::shared_ptr<Observation3DRangeScan> readObservation3DPayload(MrptArchive& ar, const ObjectHeader& h,
                                                                 const std::string& images_dir);

/// The object count of a container (CSensoryFrame v0–v2, CActionCollection, CRawlog, after
/// the header), checked for plausibility.
std::uint64_t containerSize(MrptArchive& ar, const ObjectHeader& h);

/// A CObservationComment's payload and end marker into `text`: v0 (text, timestamp; what MRPT
/// up to 2.11.11 writes) or v1 (and the sensor label, from 2.11.12). False, reading nothing, for
/// another version.
bool readComment(MrptArchive& ar, const ObjectHeader& h, std::string& text);

/// Steps over an object, end marker included, of a class with a known layout that maps do not
/// take: CObservationComment (its text into `comment`), CObservationIMU, CObservationBearingRange,
/// CObservationImage. False for other classes and versions.
bool skipKnownObject(MrptArchive& ar, const ObjectHeader& h, std::string& comment);

}  // namespace rangemap::io::detail
