#include <rangemap/maps/io/PlyFile.h>

#include <rangemap/files/AtomicFile.h>

#include <cstring>
#include <limits>
#include <sstream>

namespace rangemap::io {

void writePly(const MapCloud& cloud, const std::string& path, PlyEncoding encoding) {
  const bool colour = !cloud.colours.empty();
  std::ostringstream os;
  os << "ply\nformat " << (encoding == PlyEncoding::ascii ? "ascii" : "binary_little_endian") << " 1.0\n"
     << "comment written by rangemap\n"
     << "element vertex " << cloud.points.size() << "\n"
     << "property float x\nproperty float y\nproperty float z\n";
  if (colour) os << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  os << "end_header\n";
  std::string bytes = os.str();
  std::ostringstream body;
  body.precision(std::numeric_limits<float>::max_digits10);
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3f w = cloud.worldPoint(i);
    if (encoding == PlyEncoding::ascii) {
      body << w.x() << ' ' << w.y() << ' ' << w.z();
      if (colour) body << ' ' << int(cloud.colours[i].r) << ' ' << int(cloud.colours[i].g) << ' ' << int(cloud.colours[i].b);
      body << '\n';
    } else {
      char rec[15];
      std::memcpy(rec, w.data(), 12);  // the host is little-endian (checked in observation)
      if (colour) std::memcpy(rec + 12, &cloud.colours[i], 3);
      body.write(rec, colour ? 15 : 12);
    }
  }
  bytes += body.str();
  writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

}  // namespace rangemap::io
