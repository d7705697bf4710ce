#include "MrptClasses.h"
#include "MrptObservations.h"

#include <rangemap/observation/LazyLoadPath.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace rangemap::io::detail {
namespace {

constexpr std::uint32_t kMaxCloudPoints = 1u << 26;

/// A points map's content before it becomes an observation's points.
struct Cloud {
  std::vector<float> x, y, z;
  std::vector<float> intensity;   // empty, or one per point
  std::vector<float> r, g, b;     // empty, or one per point, in [0, 1]
};

std::uint32_t pointCount(MrptArchive& ar, const ObjectHeader& h) {
  const std::uint64_t at = ar.offset();
  const auto n = ar.read<std::uint32_t>("point count");
  if (n > kMaxCloudPoints) ar.fail(h.name + ": " + std::to_string(n) + " points is not plausible", at);
  return n;
}

void readXyz(MrptArchive& ar, const ObjectHeader& h, Cloud& c) {
  const std::uint32_t n = pointCount(ar, h);
  ar.readArray(c.x, n, "x");
  ar.readArray(c.y, n, "y");
  ar.readArray(c.z, n, "z");
}

/// u32 n + n floats: a colour channel or a per-point field, of the cloud's length.
void readChannel(MrptArchive& ar, const ObjectHeader& h, std::size_t points, std::vector<float>& out, const char* what) {
  const std::uint64_t at = ar.offset();
  const auto n = ar.read<std::uint32_t>(what);
  if (n != 0 && n != points) ar.fail(h.name + ": " + what + " has " + std::to_string(n) + " values for " + std::to_string(points) + " points", at);
  ar.readArray(out, n, what);
}

void readGenericParams(MrptArchive& ar) {
  const ObjectHeader p = ar.expectHeader({"TMapGenericParams"}, "a TMapGenericParams");
  if (p.version != 0) ar.failUnsupportedVersion(p);
  ar.skipBytes(3, "TMapGenericParams");
  ar.readEndMarker(p);
}

/// The insertion-options block (v0: MRPT ≤ 2.15.2; v1 drops disableDeletion), then the
/// likelihood-options block (mrpt-reference-2 §13.6).
void readInsertionAndLikelihood(MrptArchive& ar) {
  const std::uint64_t at = ar.offset();
  const auto version = ar.read<std::int8_t>("insertion options version");
  if (version != 0 && version != 1) ar.fail("points map: insertion options v" + std::to_string(version) + " unknown", at);
  ar.skipBytes(version == 0 ? 4 + 3 + 1 + 1 + 4 + 4 + 1 : 4 + 2 + 1 + 1 + 4 + 4 + 1, "insertion options");
  const std::uint64_t likelihood_at = ar.offset();
  if (ar.read<std::int8_t>("likelihood options version") != 0) ar.fail("points map: likelihood options version unknown", likelihood_at);
  ar.skipBytes(8 + 8 + 4, "likelihood options");
}

void readRenderBlock(MrptArchive& ar) {
  const std::uint64_t at = ar.offset();
  if (ar.read<std::int8_t>("render options version") != 0) ar.fail("points map: render options version unknown", at);
  ar.skipBytes(4 + 16 + 1, "render options");
}

void readPointsMapPayload(MrptArchive& ar, const ObjectHeader& h, Cloud& c) {
  auto unsupported = [&] { ar.fail(h.name + " v" + std::to_string(h.version) + ": not a points map this reader knows", h.offset); };
  readXyz(ar, h, c);
  const std::size_t n = c.x.size();
  if (h.bare == "CSimplePointsMap") {
    if (h.version < 8 || h.version > 10) unsupported();
    h.version == 8 ? void(ar.readBool("disableSaveAs3DObject")) : readGenericParams(ar);
  } else if (h.bare == "CColouredPointsMap" && (h.version == 8 || h.version == 9)) {
    readChannel(ar, h, n, c.r, "red");
    readChannel(ar, h, n, c.g, "green");
    readChannel(ar, h, n, c.b, "blue");
    h.version == 8 ? void(ar.readBool("disableSaveAs3DObject")) : readGenericParams(ar);
  } else if (h.bare == "CWeightedPointsMap" && h.version == 2) {
    ar.skipBytes(std::uint64_t(n) * 4, "weights");
    readGenericParams(ar);
  } else if (h.bare == "CPointsMapXYZIRT" && h.version == 0) {
    readChannel(ar, h, n, c.intensity, "intensity");
    std::vector<std::uint16_t> ring;
    const std::uint64_t at = ar.offset();
    const auto rings = ar.read<std::uint32_t>("ring count");
    if (rings != 0 && rings != n) ar.fail(h.name + ": ring count differs from the point count", at);
    ar.readArray(ring, rings, "ring");
    std::vector<float> time;
    readChannel(ar, h, n, time, "time");
  } else {
    unsupported();
  }
  readInsertionAndLikelihood(ar);
  if (h.bare == "CSimplePointsMap" && h.version == 10) readRenderBlock(ar);
}

/// Any points map; CPointsMapXYZI v0 writes its intensities as n more floats without a count.
void readPointsMap(MrptArchive& ar, const ObjectHeader& h, Cloud& c) {
  if (h.bare != "CPointsMapXYZI") {
    readPointsMapPayload(ar, h, c);
    return;
  }
  if (h.version != 0) ar.failUnsupportedVersion(h);
  readXyz(ar, h, c);
  ar.readArray(c.intensity, c.x.size(), "intensity");
  readInsertionAndLikelihood(ar);
}

Cloud readFramedPointsMap(MrptArchive& ar) {
  Cloud c;
  const ObjectHeader h = ar.readHeader("the cloud's points map");
  if (h.is_null) return c;
  readPointsMap(ar, h, c);
  ar.readEndMarker(h);
  return c;
}

/// A KITTI .bin (x y z intensity floats; gzip when the name ends in .gz, as MRPT reads it).
Cloud readKittiBin(const std::string& path) {
  CompressedInputFile in(path);
  Cloud c;
  std::vector<float> v;
  for (float value; in.read(&value, 4) == 4;) {
    v.push_back(value);
    if (v.size() > std::size_t{kMaxCloudPoints} * 4) throw FileError(path, "implausibly large scan");
  }
  if (v.size() % 4 != 0 || !in.eof()) throw FileError(path, "not a whole number of x y z intensity records");
  for (std::size_t i = 0; i + 3 < v.size(); i += 4) {
    c.x.push_back(v[i]), c.y.push_back(v[i + 1]), c.z.push_back(v[i + 2]), c.intensity.push_back(v[i + 3]);
  }
  return c;
}

/// A text matrix, one point a row: x y [z], x y z intensity, or x y z r g b.
Cloud readTextCloud(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open the cloud's text file");
  Cloud c;
  std::string line;
  for (std::size_t row = 1; std::getline(in, line); ++row) {
    std::istringstream fields(line);
    std::vector<float> v;
    for (float f; fields >> f;) v.push_back(f);
    if (v.empty()) continue;
    if (v.size() < 2 || v.size() == 5 || v.size() > 6) throw FileError(path, "line " + std::to_string(row) + ": " + std::to_string(v.size()) + " columns");
    c.x.push_back(v[0]), c.y.push_back(v[1]), c.z.push_back(v.size() > 2 ? v[2] : 0.0f);
    if (v.size() == 4) c.intensity.push_back(v[3]);
    if (v.size() == 6) c.r.push_back(v[3]), c.g.push_back(v[4]), c.b.push_back(v[5]);
  }
  const std::size_t n = c.x.size();
  if ((!c.intensity.empty() && c.intensity.size() != n) || (!c.r.empty() && c.r.size() != n)) throw FileError(path, "rows differ in their columns");
  return c;
}

Cloud readExternalCloud(MrptArchive& ar, std::uint8_t storage, const std::string& images_dir) {
  const std::string file = ar.readString("external cloud file", 4096);
  const std::string path = resolveLazyLoadPath(images_dir, file);
  if (storage == 1) {
    CompressedInputFile in(path);
    MrptArchive inner(in);
    return readFramedPointsMap(inner);
  }
  return storage == 2 ? readKittiBin(path) : readTextCloud(path);
}

std::uint8_t colourByte(float v) { return static_cast<std::uint8_t>(std::clamp(std::lround(v * 255.0f), 0L, 255L)); }

/// The cloud's points, intensities and colours into `obs`, made by ofSensorPoints.
void moveCloudInto(Cloud& c, Observation3DRangeScan& obs) {
  const std::size_t n = c.x.size();
  std::copy(c.x.begin(), c.x.end(), obs.points3D_x.begin());
  std::copy(c.y.begin(), c.y.end(), obs.points3D_y.begin());
  std::copy(c.z.begin(), c.z.end(), obs.points3D_z.begin());
  obs.points3D_intensity = std::move(c.intensity);
  if (c.r.size() == n && c.g.size() == n && c.b.size() == n && n > 0) {
    obs.points3D_rgb.resize(n);
    for (std::size_t i = 0; i < n; ++i) obs.points3D_rgb[i] = RGB8{colourByte(c.r[i]), colourByte(c.g[i]), colourByte(c.b[i])};
  }
}

}  // namespace

std::shared_ptr<Observation3DRangeScan> readPointCloudPayload(MrptArchive& ar, const ObjectHeader& h, const std::string& images_dir) {
  if (h.version != 0) ar.failUnsupportedVersion(h);
  const std::string label = ar.readString("sensorLabel", 4096);
  const auto timestamp = ar.read<std::uint64_t>("timestamp");
  const Pose3D sensor_pose = readPose3D(ar);
  const std::uint64_t at = ar.offset();
  const auto storage = ar.read<std::uint8_t>("point cloud storage");
  if (storage > 3) ar.fail(h.name + ": storage " + std::to_string(storage) + " unknown", at);
  Cloud cloud = storage == 0 ? readFramedPointsMap(ar) : readExternalCloud(ar, storage, images_dir);
  // A cloud states no range limit.
  auto obs = std::make_shared<Observation3DRangeScan>(Observation3DRangeScan::ofSensorPoints(
      cloud.x.size(), sensor_pose, timestamp, label, std::numeric_limits<float>::max()));
  moveCloudInto(cloud, *obs);
  return obs;
}

}  // namespace rangemap::io::detail
