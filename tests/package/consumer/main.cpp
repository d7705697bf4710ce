// An outside project using the installed rangemap: projects a tiny depth image, inserts it into
// an OctoMap octree through the integration, and writes the map as .bt and a top view .png.
#include <rangemap/integration/InsertObservation.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/VoxelCloud.h>
#include <rangemap/maps/io/OctreeFiles.h>
#include <rangemap/maps/io/PreviewPng.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <cstdio>
#include <filesystem>

int main(int argc, char** argv) {
  rangemap::Observation3DRangeScan obs;
  obs.hasRangeImage = true;
  obs.cameraParams.fx = obs.cameraParams.fy = 10;
  obs.cameraParams.cx = obs.cameraParams.cy = 1.5;
  obs.rangeImage_setSize(4, 4);
  obs.rangeImage.setConstant(2.0f);
  obs.project3DPointsFromDepthImage();

  rangemap::OccupancyOctree map;
  const rangemap::Pose3D robot(1, 2, 0, 0.5, 0, 0);
  if (!obs.insertObservationInto(&map, &robot)) return 1;
  const std::string out = (std::filesystem::path(argc > 1 ? argv[1] : ".") / "consumer.bt").string();
  rangemap::io::writeBt(map, out);
  // The preview's drawing is a module (librangemap_preview.so) found at run time.
  const std::string preview = (std::filesystem::path(argc > 1 ? argv[1] : ".") / "consumer.png").string();
  rangemap::io::writeTopViewPng(rangemap::occupiedVoxelCentres(map), map.resolution(), preview);
  std::printf("consumer: %zu points, %zu leaves, wrote %s\n", obs.points3D_x.size(), map.leafCount(), out.c_str());
  return obs.points3D_x.size() == 16 && std::filesystem::file_size(out) > 0 && std::filesystem::file_size(preview) > 0 ? 0 : 1;
}
