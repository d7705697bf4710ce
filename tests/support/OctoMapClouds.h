#pragma once

// The input OctoMap's own insertion (the reference of parity tests and the baseline of
// benchmarks) takes.
#include <rangemap/maps/Scan.h>

#include <octomap/Pointcloud.h>
#include <octomap/octomap_types.h>

namespace rangemap::test {

inline octomap::Pointcloud toOctomapCloud(const Scan& scan) {
  octomap::Pointcloud cloud;
  cloud.reserve(scan.points.size());
  for (const auto& p : scan.points) cloud.push_back(p.x(), p.y(), p.z());
  return cloud;
}

inline octomap::point3d octomapOrigin(const Scan& scan) {
  return octomap::point3d(scan.origin.x(), scan.origin.y(), scan.origin.z());
}

}  // namespace rangemap::test
