#include <rangemap/maps/io/PlyFile.h>

#include <rangemap/files/AtomicFile.h>

#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>

namespace rangemap::io {

namespace {

/// The vertices as T coordinates (float, or double for a cloud that needs it) and uchar colours.
template <class T>
std::string vertices(const MapCloud& cloud, PlyEncoding encoding) {
  const bool colour = !cloud.colours.empty();
  std::ostringstream body;
  body.precision(std::numeric_limits<T>::max_digits10);
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Matrix<T, 3, 1> w = cloud.worldPointAs<T>(i);
    if (encoding == PlyEncoding::ascii) {
      body << w.x() << ' ' << w.y() << ' ' << w.z();
      if (colour) body << ' ' << int(cloud.colours[i].r) << ' ' << int(cloud.colours[i].g) << ' ' << int(cloud.colours[i].b);
      body << '\n';
    } else {
      char rec[3 * sizeof(T) + 3];
      std::memcpy(rec, w.data(), 3 * sizeof(T));  // the host is little-endian (checked in observation)
      if (colour) std::memcpy(rec + 3 * sizeof(T), &cloud.colours[i], 3);
      body.write(rec, static_cast<std::streamsize>(3 * sizeof(T) + (colour ? 3 : 0)));
    }
  }
  return body.str();
}

}  // namespace

void writePly(const MapCloud& cloud, const std::string& path, PlyEncoding encoding) {
  const bool colour = !cloud.colours.empty();
  const bool doubles = cloud.needsDoublePrecision();
  const char* type = doubles ? "double" : "float";
  std::ostringstream os;
  os << "ply\nformat " << (encoding == PlyEncoding::ascii ? "ascii" : "binary_little_endian") << " 1.0\n"
     << "comment written by rangemap\n"
     << "element vertex " << cloud.points.size() << "\n"
     << "property " << type << " x\nproperty " << type << " y\nproperty " << type << " z\n";
  if (colour) os << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  os << "end_header\n";
  std::string bytes = os.str();
  bytes += doubles ? vertices<double>(cloud, encoding) : vertices<float>(cloud, encoding);
  writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

}  // namespace rangemap::io
