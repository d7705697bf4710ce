// A fresh process that writes one small cloud as binary .pcd with rangemap's writePcd.
#include "write_pcd_common.h"

#include <rangemap/maps/io/PcdFile.h>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  rangemap::MapCloud cloud;
  for (std::size_t i = 0; i < rangemap::probe::kPoints; ++i) {
    cloud.points.emplace_back(rangemap::probe::helixX(i), rangemap::probe::helixY(i), rangemap::probe::helixZ(i));
  }
  rangemap::io::writePcd(cloud, argv[1], rangemap::io::PcdEncoding::binary);
  return 0;
}
