#include "CloudFragments.h"

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>
#include <rangemap/maps/io/PcdFile.h>
#include <rangemap/maps/io/PlyFile.h>
#include <rangemap/maps/io/PreviewPng.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <string_view>

namespace rangemap::app {
namespace {

constexpr std::string_view kMagic = "rangemap cloud fragment 1\n";

std::uint64_t checksum(const char* data, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ static_cast<unsigned char>(data[i])) * 0x100000001b3ull;
  return h;
}

}  // namespace

void writeCloudFragment(const std::vector<Eigen::Vector3f>& points, const std::string& path) {
  std::string bytes(kMagic);
  const std::uint64_t n = points.size();
  bytes.append(reinterpret_cast<const char*>(&n), sizeof n);
  for (const Eigen::Vector3f& p : points) bytes.append(reinterpret_cast<const char*>(p.data()), 3 * sizeof(float));
  const std::uint64_t sum = checksum(bytes.data(), bytes.size());
  bytes.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

void appendCloudFragment(const std::string& path, MapCloud& cloud) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open the cloud fragment");
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const std::size_t head = kMagic.size() + sizeof(std::uint64_t);
  if (bytes.size() < head + sizeof(std::uint64_t) || bytes.compare(0, kMagic.size(), kMagic) != 0) {
    throw FileError(path, "not a rangemap cloud fragment (or truncated)", 0);
  }
  std::uint64_t n = 0, sum = 0;
  std::memcpy(&n, bytes.data() + kMagic.size(), sizeof n);
  if (n > (bytes.size() - head - sizeof sum) / (3 * sizeof(float)) || head + n * 3 * sizeof(float) + sizeof sum != bytes.size()) {
    throw FileError(path, "damaged cloud fragment: " + std::to_string(n) + " points do not fit its " + std::to_string(bytes.size()) + " bytes",
                    kMagic.size());
  }
  std::memcpy(&sum, bytes.data() + bytes.size() - sizeof sum, sizeof sum);
  if (sum != checksum(bytes.data(), bytes.size() - sizeof sum)) throw FileError(path, "damaged cloud fragment: checksum mismatch");
  const char* at = bytes.data() + head;
  for (std::uint64_t i = 0; i < n; ++i, at += 3 * sizeof(float)) {
    Eigen::Vector3f p;
    std::memcpy(p.data(), at, 3 * sizeof(float));
    cloud.points.push_back(p);
  }
}

void writeCloudOutput(const MapCloud& cloud, const std::string& extension, const std::string& path, const MapBuildConfig& config) {
  if (extension == ".pcd") {
    const auto enc = config.pcd_encoding == "ascii"    ? io::PcdEncoding::ascii
                     : config.pcd_encoding == "binary" ? io::PcdEncoding::binary
                                                       : io::PcdEncoding::binary_compressed;
    io::writePcd(cloud, path, enc);
  } else if (extension == ".ply") {
    io::writePly(cloud, path, config.ply_encoding == "ascii" ? io::PlyEncoding::ascii : io::PlyEncoding::binary_little_endian);
  } else if (extension == ".png") {
    io::writeTopViewPng(cloud, config.resolution, path);
  }
}

}  // namespace rangemap::app
