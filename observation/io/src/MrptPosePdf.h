#pragma once

#include "MrptArchive.h"

#include <rangemap/core/Pose3D.h>

namespace rangemap::io::detail {

// Planar poses are returned as the 3D pose (x, y, 0, φ, 0, 0): composing those in SE(3) is
// composing them in SE(2) (mrpt-reference-2 §8.4, §14.3).

/// A framed CPose2D (v0 floats, v1 doubles).
Pose3D readPose2D(MrptArchive& ar);

/// The mean (mrpt-reference-2 §9.3) of a framed pose PDF of any class MRPT puts into simplemaps
/// and actions: CPose3DPDFGaussian/GaussianInf/Particles/SOG, CPosePDFGaussian/GaussianInf/
/// Particles/SOG, in every version MRPT has written.
Pose3D readPosePdfMean(MrptArchive& ar);

}  // namespace rangemap::io::detail
