#include <rangemap/maps/io/PcdFile.h>

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>

#include "TextNumbers.h"

#include <lzf.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

// PCD v0.7 as PCL's PCDWriter writes it for pcl::PointXYZ and pcl::PointXYZRGB: the same header
// line for line, the same records, so that PCL (and every tool built on it) reads these files as
// its own; the tests compare the ASCII and binary ones byte for byte with PCL's output. Written
// here rather than through PCL because Debian's libpcl_io pulls dozens of shared libraries (VTK,
// OpenNI, DICOM) into every process linking it, which cost each map-build run start-up time
// whether it wrote a .pcd or not (bench_pcd_files times a fresh process writing one cloud with
// either writer).
namespace rangemap::io {
namespace {

constexpr std::size_t kRgbBytes = 4;


/// PCL's rgb field: B, G, R and an opaque alpha, read as a little-endian uint32.
std::uint32_t packedRgb(const RGB8& c) {
  return 0xFF000000u | (std::uint32_t(c.r) << 16) | (std::uint32_t(c.g) << 8) | std::uint32_t(c.b);
}

template <class T>
std::string header(std::size_t n, bool colour, const char* data) {
  const std::string count = std::to_string(n);
  const std::string size = std::to_string(sizeof(T));
  std::string h = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n";
  h += colour ? "FIELDS x y z rgb\nSIZE " + size + " " + size + " " + size + " 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
              : "FIELDS x y z\nSIZE " + size + " " + size + " " + size + "\nTYPE F F F\nCOUNT 1 1 1\n";
  h += "WIDTH " + count + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + count + "\nDATA " + data + "\n";
  return h;
}

/// One line per point: x y z (and rgb as a decimal uint32).
template <class T>
void writeAscii(const MapCloud& cloud, bool colour, AtomicFileWriter& out) {
  out.write(header<T>(cloud.points.size(), colour, "ascii"));
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Matrix<T, 3, 1> w = cloud.worldPointAs<T>(i);
    detail::writeRoundTrip(out, w.x());
    out.write(" ");
    detail::writeRoundTrip(out, w.y());
    out.write(" ");
    detail::writeRoundTrip(out, w.z());
    if (colour) {
      out.write(" ");
      detail::writeInteger(out, packedRgb(cloud.colours[i]));
    }
    out.write("\n");
  }
}

/// Records of x y z (and rgb), little-endian (the host's, checked in observation).
template <class T>
void writeBinary(const MapCloud& cloud, bool colour, AtomicFileWriter& out) {
  out.write(header<T>(cloud.points.size(), colour, "binary"));
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Matrix<T, 3, 1> w = cloud.worldPointAs<T>(i);
    out.write(w.data(), 3 * sizeof(T));
    if (colour) {
      const std::uint32_t rgb = packedRgb(cloud.colours[i]);
      out.write(&rgb, sizeof rgb);
    }
  }
}

/// Each field's values for all points one after the other (x…, y…, z…, rgb…), LZF-compressed,
/// after two uint32: the compressed and the uncompressed size.
template <class T>
std::string compressedFile(const MapCloud& cloud, bool colour, const std::string& path) {
  const std::size_t n = cloud.points.size();
  const std::size_t raw_size = n * (3 * sizeof(T) + (colour ? kRgbBytes : 0));
  // PCL's limit: its reader sizes the output buffer from these 32-bit fields.
  if (raw_size / 2 * 3 > std::numeric_limits<std::uint32_t>::max()) {
    throw FileError(path, "binary_compressed PCD holds at most 4 GB / 1.5 of point data; this cloud has " +
                              std::to_string(raw_size) + " bytes (use binary)");
  }
  std::vector<std::uint8_t> planes(raw_size);
  auto* plane = reinterpret_cast<T*>(planes.data());
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Matrix<T, 3, 1> w = cloud.worldPointAs<T>(i);
    plane[i] = w.x(), plane[n + i] = w.y(), plane[2 * n + i] = w.z();
    if (colour) {
      const std::uint32_t rgb = packedRgb(cloud.colours[i]);
      std::memcpy(planes.data() + 3 * n * sizeof(T) + i * kRgbBytes, &rgb, sizeof rgb);
    }
  }
  std::string out = header<T>(n, colour, "binary_compressed");
  const std::size_t data_at = out.size() + 8;
  // LZF output exceeds its input by at most 1/32 + 1 bytes.
  out.resize(data_at + raw_size + raw_size / 16 + 16);
  const auto raw32 = static_cast<std::uint32_t>(raw_size);
  const unsigned compressed =
      lzf_compress(planes.data(), raw32, out.data() + data_at, static_cast<unsigned>(out.size() - data_at));
  if (compressed == 0) throw FileError(path, "LZF could not compress the point data");
  std::memcpy(out.data() + data_at - 8, &compressed, 4);
  std::memcpy(out.data() + data_at - 4, &raw32, 4);
  out.resize(data_at + compressed);
  return out;
}

}  // namespace

void writePcd(const MapCloud& cloud, const std::string& path, PcdEncoding encoding) {
  if (cloud.points.empty()) throw FileError(path, "nothing to write: the cloud is empty");
  const bool colour = !cloud.colours.empty();
  if (colour && cloud.colours.size() != cloud.points.size()) {
    throw FileError(path, std::to_string(cloud.colours.size()) + " colours for " + std::to_string(cloud.points.size()) +
                              " points");
  }
  const bool doubles = cloud.needsDoublePrecision();  // float64 x y z, which PCL reads
  if (encoding == PcdEncoding::binary_compressed) {
    // LZF compresses the planes whole: the one encoding that holds the file in memory, as PCL's.
    const std::string bytes = doubles ? compressedFile<double>(cloud, colour, path) : compressedFile<float>(cloud, colour, path);
    writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
    return;
  }
  AtomicFileWriter out(path);  // streamed: no copy of the cloud in memory
  if (encoding == PcdEncoding::ascii) {
    doubles ? writeAscii<double>(cloud, colour, out) : writeAscii<float>(cloud, colour, out);
  } else {
    doubles ? writeBinary<double>(cloud, colour, out) : writeBinary<float>(cloud, colour, out);
  }
  out.commit();
}

}  // namespace rangemap::io
