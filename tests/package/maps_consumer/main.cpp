// An outside project linking rangemap::maps alone: a voxel map filled from a scan of its own and
// queried through the occupancy-map contract.
#include <rangemap/maps/OccupancyMap.h>
#include <rangemap/maps/VoxelMap.h>

#include <cstdio>

int main() {
  static_assert(rangemap::OccupancyMap<rangemap::VoxelMap>);
  rangemap::VoxelMapOptions options;
  options.occupancy.resolution = 0.1;
  rangemap::VoxelMap map(options);
  rangemap::Scan scan;
  scan.origin = Eigen::Vector3f(0.05f, 0.05f, 0.05f);
  scan.points = {Eigen::Vector3f(2.05f, 0.05f, 0.05f)};
  map.insertScan(scan);
  const auto hit = map.castRay({0.05, 0.05, 0.05}, {1, 0, 0}, -1);
  std::printf("maps consumer: %zu known voxels, hit at x = %.2f\n", map.knownVoxelCount(), hit ? hit->x() : -1.0);
  return hit && map.stateAt({1.0, 0.05, 0.05}) == rangemap::Occupancy::free ? 0 : 1;
}
