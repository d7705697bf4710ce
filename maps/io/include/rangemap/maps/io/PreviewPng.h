#pragma once

#include <rangemap/maps/OccupancyOptions.h>
#include <rangemap/maps/VoxelCloud.h>

#include <functional>
#include <string>

#include <Eigen/Core>

namespace rangemap::io {

/// A top view of occupied voxels: one pixel per voxel column (x right, y up), coloured by the
/// height of the highest occupied voxel (turbo colour map, legend of the height range), on a
/// white background, with a scale bar. `resolution` is the voxel edge of the cloud. Atomic.
void writeTopViewPng(const MapCloud& occupied, double resolution, const std::string& path);

/// An occupancy slice at height z over the box [min, max] (x, y): black occupied, white free,
/// grey unknown, one pixel per `resolution`, with a scale bar. `state` answers per point.
void writeSlicePng(const std::function<Occupancy(const Eigen::Vector3d&)>& state, const Eigen::Vector2d& min,
                   const Eigen::Vector2d& max, double z, double resolution, const std::string& path);

}  // namespace rangemap::io
