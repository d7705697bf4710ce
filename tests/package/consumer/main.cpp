// An outside project using the installed rangemap: projects a tiny depth image.
#include <rangemap/observation/Observation3DRangeScan.h>

#include <cstdio>

int main() {
  rangemap::Observation3DRangeScan obs;
  obs.hasRangeImage = true;
  obs.cameraParams.fx = obs.cameraParams.fy = 10;
  obs.cameraParams.cx = obs.cameraParams.cy = 1.5;
  obs.rangeImage_setSize(4, 4);
  obs.rangeImage.setConstant(2.0f);
  obs.project3DPointsFromDepthImage();
  std::printf("consumer: %zu points\n", obs.points3D_x.size());
  return obs.points3D_x.size() == 16 ? 0 : 1;
}
