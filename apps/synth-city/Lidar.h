#pragma once

#include "City.h"

#include <vector>

namespace rangemap::synth {

/// A spinning multi-beam LiDAR on a car (64 beams from +2° to −24.9°, as KITTI's HDL-64E).
struct LidarOptions {
  int beams = 64;
  int azimuth_steps = 1024;  ///< rays per beam and turn
  double top_deg = 2.0, bottom_deg = -24.9;
  double max_range = 100.0;
  double height = 1.73;  ///< above the street
  double noise = 0.01;   ///< range noise, uniform in ±noise metres
};

/// Where the car is when a scan is taken: on the street plane, heading `yaw` (radians, from +x).
struct CarPose {
  double x, y, yaw;
};

/// The car driving the streets at `speed` m/s, one pose every 1/`rate` s: it keeps to the right
/// lane and at each crossing goes on, left or right (never off the grid, never back), as the seed
/// decides.
std::vector<CarPose> driveStreets(const City& city, int scans, double speed, double rate, double lane, std::uint64_t seed);

/// One turn of the LiDAR at `pose`: x y z reflectance per return, in the sensor frame (x
/// forward, y left, z up), beam by beam; rays without a return within max_range are left out.
std::vector<float> scanCity(const City& city, const CarPose& pose, const LidarOptions& lidar, std::uint64_t seed);

}  // namespace rangemap::synth
