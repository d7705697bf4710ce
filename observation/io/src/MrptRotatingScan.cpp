#include "MrptClasses.h"
#include "MrptObservations.h"

#include <rangemap/observation/LazyLoadPath.h>

#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace rangemap::io::detail {
namespace {

constexpr std::uint64_t kMaxPixels = std::uint64_t{1} << 26;
constexpr std::uint16_t kMaxLayers = 256;

std::uint16_t u16At(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }

/// Version 0 has two layouts (mrpt-reference-2 §12.1): MRPT ≤ 2.11.3 goes on with the range
/// image's `u16 cols, u16 rows`; ≥ 2.11.4 puts a storage byte (0, 1, 2) first, and an in-memory
/// image's dimensions after it. Told apart by looking ahead; A first, as 2.5.8 writes it.
bool isLayoutB(MrptArchive& ar, const ObservationRotatingScan& obs, std::uint64_t at) {
  std::array<std::uint8_t, 5> ahead{};
  const std::size_t got = ar.readUpTo(ahead.data(), ahead.size());
  ar.unread(ahead.data(), got);
  const auto dims = [&](std::size_t k) {
    return got >= k + 4 && u16At(&ahead[k]) == obs.columnCount && u16At(&ahead[k + 2]) == obs.rowCount;
  };
  if (dims(0)) return false;
  if (got >= 1 && (ahead[0] == 1 || ahead[0] == 2 || (ahead[0] == 0 && dims(1)))) return true;
  ar.fail("CObservationRotatingScan: the range image's size is neither " + std::to_string(obs.columnCount) + "x" +
              std::to_string(obs.rowCount) + " nor preceded by a storage byte",
          at);
}

bool plausiblePixels(std::uint64_t rows, std::uint64_t cols) { return rows * cols <= kMaxPixels; }

std::pair<std::uint16_t, std::uint16_t> readDims(MrptArchive& ar, const char* what) {
  const std::uint64_t at = ar.offset();
  const auto cols = ar.read<std::uint16_t>(what), rows = ar.read<std::uint16_t>(what);
  if (!plausiblePixels(rows, cols)) ar.fail(std::string("rotating scan: ") + what + " is implausibly large", at);
  return {rows, cols};
}

template <class Image>
void readImage(MrptArchive& ar, Image& image, std::uint16_t rows, std::uint16_t cols, const char* what) {
  using T = typename Image::Scalar;
  std::vector<T> v;
  ar.readArray(v, std::uint64_t(rows) * cols, what);
  image = Eigen::Map<Image>(v.data(), rows, cols);
}

/// Fields 15–18: the images, the extra layers and (layout B) the organised points.
void readImages(MrptArchive& ar, ObservationRotatingScan& obs, bool layout_b) {
  const auto [rows, cols] = readDims(ar, "range image size");
  readImage(ar, obs.rangeImage, rows, cols, "range image");
  const std::uint64_t at = ar.offset();
  const auto [irows, icols] = readDims(ar, "intensity image size");
  if (irows * icols != 0 && (irows != rows || icols != cols)) ar.fail("rotating scan: intensity and range images differ in size", at);
  readImage(ar, obs.intensityImage, irows, icols, "intensity image");
  const std::uint64_t layers_at = ar.offset();
  const auto layers = ar.read<std::uint16_t>("layer count");
  if (layers > kMaxLayers) ar.fail("rotating scan: " + std::to_string(layers) + " layers is not plausible", layers_at);
  for (std::uint16_t k = 0; k < layers; ++k) {
    const std::string name = ar.readString("layer name", 4096);
    readImage(ar, obs.rangeOtherLayers[name], rows, cols, "range layer");
  }
  if (!layout_b) return;
  const std::uint64_t points_at = ar.offset();
  const auto [prows, pcols] = readDims(ar, "organised points size");
  if (prows * pcols != 0 && (prows != rows || pcols != cols)) ar.fail("rotating scan: organised points and range image differ in size", points_at);
  std::vector<float> v;
  ar.readArray(v, std::uint64_t(prows) * pcols * 3, "organised points");
  obs.organizedPoints = Eigen::Map<ObservationRotatingScan::PointImage>(v.data(), Eigen::Index(prows) * pcols, 3);
}

/// Storage 2: one line per pixel, "x y z range_m intensity row col".
void readTextPixels(const std::string& path, ObservationRotatingScan& obs) {
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open the rotating scan's text file");
  const Eigen::Index rows = obs.rowCount, cols = obs.columnCount;
  if (!plausiblePixels(std::uint64_t(rows), std::uint64_t(cols))) {
    throw FileError(path, "the scan's " + std::to_string(rows) + "x" + std::to_string(cols) + " pixels are implausibly many");
  }
  obs.rangeImage = ObservationRotatingScan::U16Image::Zero(rows, cols);
  obs.intensityImage = ObservationRotatingScan::U8Image::Zero(rows, cols);
  obs.organizedPoints = ObservationRotatingScan::PointImage::Zero(rows * cols, 3);
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    std::istringstream f(line);
    float x, y, z, range, intensity;
    long r, c;
    if (!(f >> x >> y >> z >> range >> intensity >> r >> c)) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      throw FileError(path, "line " + std::to_string(n) + ": expected x y z range intensity row col");
    }
    if (r < 0 || r >= rows || c < 0 || c >= cols || !(range >= 0) || !std::isfinite(range)) {
      throw FileError(path, "line " + std::to_string(n) + ": pixel or range out of the scan's bounds");
    }
    obs.rangeImage(r, c) = static_cast<std::uint16_t>(std::min(65535.0, std::round(range / obs.rangeResolution)));
    obs.intensityImage(r, c) = static_cast<std::uint8_t>(std::clamp(intensity, 0.0f, 255.0f));
    obs.organizedPoints.row(r * cols + c) << x, y, z;
  }
}

void readExternalPixels(MrptArchive& ar, std::uint8_t storage, const std::string& images_dir, ObservationRotatingScan& obs) {
  const std::string path = resolveLazyLoadPath(images_dir, ar.readString("external file", 4096));
  if (storage == 2) {
    readTextPixels(path, obs);
    return;
  }
  CompressedInputFile in(path);
  MrptArchive inner(in);
  readImages(inner, obs, true);
}

void readHeaderFields(MrptArchive& ar, const ObjectHeader& h, ObservationRotatingScan& obs) {
  obs.timestamp = ar.read<std::uint64_t>("timestamp");
  obs.sensorLabel = ar.readString("sensorLabel", 4096);
  obs.rowCount = ar.read<std::uint16_t>("rowCount");
  obs.columnCount = ar.read<std::uint16_t>("columnCount");
  obs.rangeResolution = ar.read<double>("rangeResolution");
  obs.startAzimuth = ar.read<double>("startAzimuth");
  obs.azimuthSpan = ar.read<double>("azimuthSpan");
  obs.sweepDuration = ar.read<double>("sweepDuration");
  obs.lidarModel = ar.readString("lidarModel", 4096);
  obs.minRange = ar.read<double>("minRange");
  obs.maxRange = ar.read<double>("maxRange");
  for (double v : {obs.rangeResolution, obs.startAzimuth, obs.azimuthSpan, obs.sweepDuration, obs.minRange, obs.maxRange}) {
    if (!std::isfinite(v)) ar.fail("CObservationRotatingScan: a non-finite resolution, azimuth, duration or range", h.offset);
  }
  if (!(obs.rangeResolution > 0)) ar.fail("CObservationRotatingScan: rangeResolution must be > 0", h.offset);
  obs.sensorPose = readPose3D(ar);
  obs.originalReceivedTimestamp = ar.read<std::uint64_t>("originalReceivedTimestamp");
  obs.has_satellite_timestamp = ar.readBool("has_satellite_timestamp");
}

}  // namespace

std::shared_ptr<ObservationRotatingScan> readRotatingScanPayload(MrptArchive& ar, const ObjectHeader& h, const std::string& images_dir) {
  if (h.version != 0) ar.failUnsupportedVersion(h);
  auto obs = std::make_shared<ObservationRotatingScan>();
  readHeaderFields(ar, h, *obs);
  const std::uint64_t at = ar.offset();
  const bool layout_b = isLayoutB(ar, *obs, at);
  if (layout_b) {
    const auto storage = ar.read<std::uint8_t>("storage");
    if (storage != 0) {
      readExternalPixels(ar, storage, images_dir, *obs);
      return obs;
    }
  }
  readImages(ar, *obs, layout_b);
  return obs;
}

}  // namespace rangemap::io::detail
