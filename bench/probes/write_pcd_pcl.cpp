// A fresh process that writes one small cloud as binary .pcd with PCL's PCDWriter.
#include "write_pcd_common.h"

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (std::size_t i = 0; i < rangemap::probe::kPoints; ++i) {
    cloud.emplace_back(rangemap::probe::helixX(i), rangemap::probe::helixY(i), rangemap::probe::helixZ(i));
  }
  return pcl::PCDWriter().writeBinary(argv[1], cloud) == 0 ? 0 : 1;
}
