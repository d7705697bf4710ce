#include "MrptClasses.h"
#include "MrptObservations.h"

#include <cmath>
#include <cstring>

namespace rangemap::io::detail {
namespace {

constexpr std::uint32_t kMaxPackets = 1u << 16;  // a revolution is 75 (VLP-16) to ~350 packets
constexpr std::uint32_t kMaxPoints = 1u << 24;

/// A plain vector (u32 n, n elements), n checked before anything is allocated.
template <class T>
void readPlainVector(MrptArchive& ar, std::vector<T>& out, const char* what) {
  const std::uint64_t at = ar.offset();
  const auto n = ar.read<std::uint32_t>(what);
  if (n > kMaxPoints) ar.fail(std::string("Velodyne scan: ") + what + " size " + std::to_string(n) + " is not plausible", at);
  ar.readArray(out, n, what);
}

/// The STL-framed vector header of mrpt-reference-2 §8.2: "std::vector", the element type, n.
std::uint32_t readStlVectorHeader(MrptArchive& ar, const std::string& element, const char* what) {
  const std::uint64_t at = ar.offset();
  const std::string container = ar.readString(what, 64), type = ar.readString(what, 64);
  if (container != "std::vector" || type != element) {
    ar.fail(std::string("Velodyne scan: ") + what + ": expected std::vector of " + element + ", found " + container + " of " + type, at);
  }
  const auto n = ar.read<std::uint32_t>(what);
  if (n > kMaxPoints) ar.fail(std::string("Velodyne scan: ") + what + " size " + std::to_string(n) + " is not plausible", at);
  return n;
}

void readCalibration(MrptArchive& ar, ObservationVelodyneScan& obs) {
  const std::uint64_t at = ar.offset();
  const auto lasers = ar.read<std::uint32_t>("laser count");
  if (lasers != 0 && lasers != 16 && lasers != 32 && lasers != 64) {
    ar.fail("Velodyne scan: calibration for " + std::to_string(lasers) +
                " lasers; VLP-16, HDL-32 and HDL-64 have 16, 32 and 64",
            at);
  }
  obs.calibration.resize(lasers);
  for (VelodyneLaserCalibration& c : obs.calibration) {
    double v[9];
    for (double& x : v) x = ar.read<double>("laser calibration");
    c = {v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8]};
  }
}

/// The stored points (usually none) and, from v2, their extras, which are not kept.
void readStoredPoints(MrptArchive& ar, const ObjectHeader& h, ObservationVelodyneScan& obs) {
  VelodynePoints& pc = obs.point_cloud;
  readPlainVector(ar, pc.x, "point_cloud.x");
  readPlainVector(ar, pc.y, "point_cloud.y");
  readPlainVector(ar, pc.z, "point_cloud.z");
  readPlainVector(ar, pc.intensity, "point_cloud.intensity");
  if (pc.y.size() != pc.x.size() || pc.z.size() != pc.x.size() || (!pc.intensity.empty() && pc.intensity.size() != pc.x.size())) {
    ar.fail("Velodyne scan: the stored point cloud's fields differ in length", h.offset);
  }
  obs.has_satellite_timestamp = h.version >= 1 ? ar.readBool("has_satellite_timestamp") : false;
  if (h.version < 2) return;
  ar.skipBytes(std::uint64_t(readStlVectorHeader(ar, "uint64_t", "point_cloud.timestamp")) * 8, "point timestamps");
  std::vector<float> azimuth;
  readPlainVector(ar, azimuth, "point_cloud.azimuth");
  readPlainVector(ar, pc.laser_id, "point_cloud.laser_id");
  const std::uint32_t lasers = readStlVectorHeader(ar, "std::vector<uint64_t>", "point_cloud.pointsForLaserID");
  for (std::uint32_t i = 0; i < lasers; ++i) {
    std::vector<std::uint64_t> indices;
    readPlainVector(ar, indices, "pointsForLaserID");
  }
  if (!pc.laser_id.empty() && pc.laser_id.size() != pc.x.size()) ar.fail("Velodyne scan: laser ids differ in length from the points", h.offset);
}

}  // namespace

std::shared_ptr<ObservationVelodyneScan> readVelodynePayload(MrptArchive& ar, const ObjectHeader& h) {
  if (h.version > 2) ar.failUnsupportedVersion(h);
  auto obs = std::make_shared<ObservationVelodyneScan>();
  obs->timestamp = ar.read<std::uint64_t>("timestamp");
  obs->sensorLabel = ar.readString("sensorLabel", 4096);
  obs->minRange = ar.read<double>("minRange");
  obs->maxRange = ar.read<double>("maxRange");
  if (!std::isfinite(obs->minRange) || !std::isfinite(obs->maxRange)) ar.fail("Velodyne scan: range limits are not finite", h.offset);
  obs->sensorPose = readPose3D(ar);
  const std::uint64_t at = ar.offset();
  const auto packets = ar.read<std::uint32_t>("packet count");
  if (packets > kMaxPackets) ar.fail("Velodyne scan: " + std::to_string(packets) + " packets is not plausible", at);
  obs->scan_packets.resize(packets);
  for (VelodyneRawPacket& p : obs->scan_packets) ar.readBytes(p.bytes.data(), p.bytes.size(), "Velodyne packet");
  readCalibration(ar, *obs);
  readStoredPoints(ar, h, *obs);
  if (obs->calibration.empty() && obs->point_cloud.size() == 0 && !obs->scan_packets.empty()) {
    ar.fail("Velodyne scan: packets without a calibration to turn them into points", h.offset);
  }
  return obs;
}

}  // namespace rangemap::io::detail
