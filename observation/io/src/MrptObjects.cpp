#include "MrptClasses.h"

#include <cstring>
#include <optional>
#include <vector>

namespace rangemap::io::detail {
namespace {

constexpr std::uint32_t kMaxChildren = 1u << 24;

/// CObservationIMU v1–v3: length-prefixed vectors.
void skipImuVectors(MrptArchive& ar) {
  const std::uint64_t at = ar.offset();
  const auto flags = ar.read<std::uint32_t>("dataIsPresent size");
  if (flags > 1024) ar.fail("IMU: field count " + std::to_string(flags) + " is not plausible", at);
  ar.skipBytes(flags, "dataIsPresent");
  ar.read<std::uint64_t>("timestamp");
  const auto values = ar.read<std::uint32_t>("rawMeasurements size");
  if (values > 1024) ar.fail("IMU: measurement count " + std::to_string(values) + " is not plausible", at);
  ar.skipBytes(std::uint64_t(values) * 8, "rawMeasurements");
  ar.readString("sensorLabel", 4096);
}

/// Whether `bytes` hold a CObservationIMU v4 payload (after the sensor pose) with `fields`
/// fields: that many 0/1 flags, a timestamp, that many doubles and a printable sensor label,
/// then the end-of-object marker. Returns the payload length without the marker.
std::optional<std::size_t> imuV4Length(const std::vector<std::uint8_t>& bytes, std::size_t fields) {
  const std::size_t label_at = fields + 8 + 8 * fields;
  if (bytes.size() < label_at + 4) return std::nullopt;
  for (std::size_t i = 0; i < fields; ++i) {
    if (bytes[i] > 1) return std::nullopt;
  }
  std::uint32_t label_length = 0;
  std::memcpy(&label_length, bytes.data() + label_at, 4);
  const std::size_t end = label_at + 4 + std::size_t{label_length};
  if (label_length > 4096 || bytes.size() <= end || bytes[end] != 0x88) return std::nullopt;
  for (std::size_t i = label_at + 4; i < end; ++i) {
    if (bytes[i] < 0x20 || bytes[i] == 0x7f) return std::nullopt;
  }
  return end;
}

/// CObservationIMU v4 stores std::array members with no length prefix, and their length is
/// MRPT's count of IMU fields when the file was written (31 today; the enum has grown over the
/// releases). The count is found by looking ahead for the one length at which the layout ends
/// on the end marker; the bytes read past it are handed back.
void skipImuArrays(MrptArchive& ar) {
  constexpr std::size_t kMinFields = 15, kMaxFields = 64;
  const std::uint64_t at = ar.offset();
  std::vector<std::uint8_t> ahead(kMaxFields * 9 + 12 + 4096 + 1);
  ahead.resize(ar.readUpTo(ahead.data(), ahead.size()));
  std::optional<std::size_t> length;
  std::size_t fields = 0;
  for (std::size_t n = kMinFields; n <= kMaxFields; ++n) {
    const auto candidate = imuV4Length(ahead, n);
    if (!candidate) continue;
    if (length) ar.fail("CObservationIMU v4: the field count is ambiguous (" + std::to_string(fields) + " or " +
                            std::to_string(n) + ")", at);
    length = candidate;
    fields = n;
  }
  if (!length) ar.fail("CObservationIMU v4: no field count between 15 and 64 fits the data", at);
  ar.unread(ahead.data() + *length, ahead.size() - *length);
}

bool skipImu(MrptArchive& ar, const ObjectHeader& h) {
  if (h.version < 1 || h.version > 4) return false;
  readPose3D(ar);
  if (h.version == 4) {
    skipImuArrays(ar);
  } else {
    skipImuVectors(ar);
  }
  return true;
}

/// CObservationBearingRange v0–v3 (landmark observations: range, yaw, pitch and an ID each).
bool skipBearingRange(MrptArchive& ar, const ObjectHeader& h) {
  if (h.version > 3) return false;
  ar.skipBytes(h.version >= 3 ? 4 * 4 : 3 * 4, "sensor distances and field of view");
  readPose3D(ar);
  if (h.version >= 2) ar.read<std::uint64_t>("timestamp");
  bool covariances = false;
  if (h.version >= 3) {
    covariances = ar.readBool("validCovariances");
    if (!covariances) ar.skipBytes(3 * 4, "sensor std");
  }
  const std::uint64_t at = ar.offset();
  const auto n = ar.read<std::uint32_t>("landmark count");
  if (n > (1u << 24)) ar.fail("bearing-range: landmark count " + std::to_string(n) + " is not plausible", at);
  if (!covariances) {
    ar.skipBytes(std::uint64_t(n) * 16, "landmarks");
  } else {
    for (std::uint32_t i = 0; i < n; ++i) {
      ar.skipBytes(16, "landmark");
      readMatrix(ar, 9);
    }
  }
  if (h.version >= 1) ar.readString("sensorLabel", 4096);
  return true;
}

/// CObservationImage v0–v4 (a camera pose, its intrinsics, one image).
bool skipImageObservation(MrptArchive& ar, const ObjectHeader& h) {
  if (h.version > 4) return false;
  readPose3D(ar);
  if (h.version >= 4) {
    readTCamera(ar);
  } else {
    readMatrix(ar, 64);  // distortion
    readMatrix(ar, 64);  // intrinsics
  }
  readImage(ar);
  if (h.version >= 1) ar.read<std::uint64_t>("timestamp");
  if (h.version == 2 || h.version == 3) ar.read<double>("focal length");
  if (h.version >= 3) ar.readString("sensorLabel", 4096);
  return true;
}

}  // namespace

bool readComment(MrptArchive& ar, const ObjectHeader& h, std::string& text) {
  if (h.version > 1) return false;
  text = ar.readString("comment text");
  ar.read<std::uint64_t>("comment timestamp");
  if (h.version == 1) ar.readString("comment sensor label", 4096);
  ar.readEndMarker(h);
  return true;
}


std::uint64_t containerSize(MrptArchive& ar, const ObjectHeader& h) {
  if (h.bare == "CSensoryFrame") {
    if (h.version > 2) ar.fail("CSensoryFrame: unsupported version " + std::to_string(h.version), h.offset);
    if (h.version <= 1) ar.read<std::uint32_t>("sensory frame ID");
    if (h.version == 0) ar.read<std::uint64_t>("sensory frame timestamp");
  } else if (h.version > 1) {
    ar.failUnsupportedVersion(h);
  }
  const std::uint64_t at = ar.offset();
  const auto n = ar.read<std::uint32_t>("object count");
  if (n > kMaxChildren) ar.fail(h.name + ": object count " + std::to_string(n) + " is not plausible", at);
  return n;
}

bool skipKnownObject(MrptArchive& ar, const ObjectHeader& h, std::string& comment) {
  if (h.bare == "CObservationComment") return readComment(ar, h, comment);
  // A skipper that returns false has read nothing it cannot explain only when it fails before
  // consuming payload; after that a mismatch shows as a missing end marker (a FileError).
  const bool skipped = (h.bare == "CObservationIMU" && skipImu(ar, h)) ||
                       (h.bare == "CObservationBearingRange" && skipBearingRange(ar, h)) ||
                       (h.bare == "CObservationImage" && skipImageObservation(ar, h));
  if (skipped) ar.readEndMarker(h);
  return skipped;
}

}  // namespace rangemap::io::detail
