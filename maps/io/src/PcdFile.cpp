#include <rangemap/maps/io/PcdFile.h>

#include <rangemap/observation/AtomicFile.h>
#include <rangemap/observation/FileError.h>

#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <limits>

namespace rangemap::io {
namespace {

template <class PointT, class Fill>
void writeCloud(const MapCloud& cloud, const std::string& path, PcdEncoding encoding, Fill&& fill) {
  pcl::PointCloud<PointT> pc;
  pc.resize(cloud.points.size());
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3d w = cloud.points[i].cast<double>() + cloud.origin;
    pc[i].x = static_cast<float>(w.x());
    pc[i].y = static_cast<float>(w.y());
    pc[i].z = static_cast<float>(w.z());
    fill(pc[i], i);
  }
  pc.width = static_cast<std::uint32_t>(pc.size());
  pc.height = 1;
  pc.is_dense = true;
  writeFileAtomicallyWith(path, [&](const std::string& tmp) {
    pcl::PCDWriter writer;
    int rc = 0;
    try {
      switch (encoding) {
      case PcdEncoding::ascii:
        rc = writer.writeASCII(tmp, pc, std::numeric_limits<float>::max_digits10);
        break;
      case PcdEncoding::binary:
        rc = writer.writeBinary(tmp, pc);
        break;
      case PcdEncoding::binary_compressed:
        rc = writer.writeBinaryCompressed(tmp, pc);
        break;
      }
    } catch (const std::exception& e) {
      throw FileError(path, std::string("PCL: ") + e.what());
    }
    if (rc != 0) throw FileError(path, "PCL could not write the cloud");
  });
}

}  // namespace

void writePcd(const MapCloud& cloud, const std::string& path, PcdEncoding encoding) {
  if (cloud.points.empty()) throw FileError(path, "nothing to write: the cloud is empty");
  if (!cloud.colours.empty()) {
    writeCloud<pcl::PointXYZRGB>(cloud, path, encoding, [&](pcl::PointXYZRGB& p, std::size_t i) {
      p.r = cloud.colours[i].r;
      p.g = cloud.colours[i].g;
      p.b = cloud.colours[i].b;
    });
  } else {
    writeCloud<pcl::PointXYZ>(cloud, path, encoding, [](pcl::PointXYZ&, std::size_t) {});
  }
}

}  // namespace rangemap::io
