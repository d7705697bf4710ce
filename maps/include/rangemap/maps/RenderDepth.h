#pragma once

#include <rangemap/core/Pose3D.h>
#include <rangemap/core/TCamera.h>
#include <rangemap/maps/ColourOctree.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/VoxelMap.h>

#include <Eigen/Core>

namespace rangemap {

/// A rendered depth image, row-major: depth(row, column) in metres along the sensor's +X; 0 where
/// the pixel's ray finds no occupied voxel. The same layout as an observation's range image.
using DepthImage = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// The depth image a pinhole camera would see of the map: for each pixel, the depth (along the
/// sensor's +X, the optical axis) at which its ray enters the first occupied voxel; 0 when none
/// lies within `max_range_m` along the ray (≤ 0: anywhere in the map). T_map_sensor is the
/// sensor frame (+X forward, +Y left, +Z up, as observations have it) in the map frame; pixel
/// rays follow the camera's intrinsics and plumb-bob distortion, as projection does. For
/// frame-to-model tracking and sensor simulation.
///
/// Each ray is one Amanatides–Woo voxel walk clipped to the map's known box that crosses a block
/// without occupied voxels in one jump and looks each other block up once for the voxels it
/// crosses there; rows run on `threads` threads (0: all of the caller's arena); no per-pixel
/// castRay. Throws std::invalid_argument for a camera that cannot project.
DepthImage renderDepth(const VoxelMap& map, const TCamera& camera, const Pose3D& T_map_sensor, double max_range_m = -1,
                       int threads = 0);

/// The same for the octrees: each ray walks OctoMap's keys and crosses every leaf that is not
/// occupied (pruned ones whole) and every subtree that does not exist (unknown space) in one
/// jump, finding each voxel's cell by one descent from the root. Occupied as the tree's
/// isNodeOccupied says (the map's occupancy_threshold).
DepthImage renderDepth(const OccupancyOctree& map, const TCamera& camera, const Pose3D& T_map_sensor, double max_range_m = -1,
                       int threads = 0);
DepthImage renderDepth(const ColourOctree& map, const TCamera& camera, const Pose3D& T_map_sensor, double max_range_m = -1,
                       int threads = 0);

}  // namespace rangemap
