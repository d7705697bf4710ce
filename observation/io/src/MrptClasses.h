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

}  // namespace rangemap::io::detail
