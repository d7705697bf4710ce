#pragma once

// KITTI Velodyne scans from the shared recorded data beside the checkout.
#include <DataPaths.h>
#include <rangemap/maps/Scan.h>

#include <cstdio>
#include <string>

namespace rangemap::test {

/// Scan `name` (e.g. "000094") of the shared KITTI odometry 00 excerpt, in the LiDAR frame, origin
/// at zero; empty when the shared data is not there.
inline Scan kittiVelodyneScan(const std::string& name) {
  Scan scan;
  const auto path = sharedData("kitti_odometry_00_excerpt/sequences/00/velodyne/" + name + ".bin");
  if (path.empty()) return scan;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return scan;
  float v[4];  // x, y, z, reflectance
  while (std::fread(v, sizeof(float), 4, f) == 4) scan.points.emplace_back(v[0], v[1], v[2]);
  std::fclose(f);
  return scan;
}

}  // namespace rangemap::test
