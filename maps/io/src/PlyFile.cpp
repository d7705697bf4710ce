#include <rangemap/maps/io/PlyFile.h>

#include <rangemap/files/AtomicFile.h>

#include "TextNumbers.h"

#include <cstring>
#include <string>

namespace rangemap::io {

namespace {

/// The vertices as T coordinates (float, or double for a cloud that needs it) and uchar colours,
/// streamed into the file.
template <class T>
void writeVertices(const MapCloud& cloud, PlyEncoding encoding, AtomicFileWriter& out) {
  const bool colour = !cloud.colours.empty();
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Matrix<T, 3, 1> w = cloud.worldPointAs<T>(i);
    if (encoding == PlyEncoding::ascii) {
      for (int k = 0; k < 3; ++k) {
        if (k > 0) out.write(" ");
        detail::writeRoundTrip(out, w[k]);
      }
      if (colour) {
        for (const std::uint8_t c : {cloud.colours[i].r, cloud.colours[i].g, cloud.colours[i].b}) {
          out.write(" ");
          detail::writeInteger(out, c);
        }
      }
      out.write("\n");
    } else {
      out.write(w.data(), 3 * sizeof(T));  // the host is little-endian (checked in observation)
      if (colour) out.write(&cloud.colours[i], 3);
    }
  }
}

}  // namespace

void writePly(const MapCloud& cloud, const std::string& path, PlyEncoding encoding) {
  const bool colour = !cloud.colours.empty();
  const bool doubles = cloud.needsDoublePrecision();
  const std::string type = doubles ? "double" : "float";
  std::string header = std::string("ply\nformat ") + (encoding == PlyEncoding::ascii ? "ascii" : "binary_little_endian") +
                       " 1.0\ncomment written by rangemap\nelement vertex " + std::to_string(cloud.points.size()) + "\n";
  for (const char* axis : {"x", "y", "z"}) header += "property " + type + " " + axis + "\n";
  if (colour) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  header += "end_header\n";
  AtomicFileWriter out(path);  // streamed: no copy of the cloud in memory
  out.write(header);
  doubles ? writeVertices<double>(cloud, encoding, out) : writeVertices<float>(cloud, encoding, out);
  out.commit();
}

}  // namespace rangemap::io
