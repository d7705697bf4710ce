#include <rangemap/observation/io/RawlogReader.h>

#include "MrptArchive.h"
#include "MrptClasses.h"

#include <cstring>
#include <filesystem>
#include <optional>

namespace rangemap::io {
namespace fs = std::filesystem;

std::string detectImagesDirectory(const std::string& rawlog_path) {
  const fs::path p(rawlog_path);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  const std::string stem = p.stem().string();
  std::error_code ec;
  for (const std::string& candidate : {stem + "_Images", stem + "_images", stem + "_IMAGES", std::string("Images")}) {
    if (fs::is_directory(dir / candidate, ec)) return (dir / candidate).string();
  }
  return (dir / (stem + "_Images")).string();
}

/// A container being read: a CSensoryFrame, CActionCollection or CRawlog with `remaining`
/// objects still to come before its end marker.
struct Container {
  detail::ObjectHeader header;
  std::uint64_t remaining;
};

struct RawlogReader::Impl {
  CompressedInputFile in;
  detail::MrptArchive ar;
  std::vector<Container> open;
  explicit Impl(const std::string& path) : in(path), ar(in) {}
};

RawlogReader::RawlogReader(const std::string& path)
    : impl_(std::make_unique<Impl>(path)), path_(path), images_dir_(detectImagesDirectory(path)) {}

RawlogReader::~RawlogReader() = default;

namespace {

constexpr std::uint32_t kMaxChildren = 1u << 24;

void readPose3DForSkip(detail::MrptArchive& ar) { detail::readPose3D(ar); }

std::uint64_t childCount(detail::MrptArchive& ar, const detail::ObjectHeader& h) {
  if (h.bare == "CSensoryFrame") {
    if (h.version > 2) ar.fail("CSensoryFrame: unsupported version " + std::to_string(h.version), h.offset);
    if (h.version <= 1) ar.read<std::uint32_t>("sensory frame ID");
    if (h.version == 0) ar.read<std::uint64_t>("sensory frame timestamp");
  } else if (h.version > 1) {
    ar.fail(h.name + ": unsupported version " + std::to_string(h.version), h.offset);
  }
  const std::uint64_t at = ar.offset();
  const auto n = ar.read<std::uint32_t>("object count");
  if (n > kMaxChildren) ar.fail(h.name + ": object count " + std::to_string(n) + " is not plausible", at);
  return n;
}

/// CPose2D: v0 three floats, v1 three doubles (x, y, phi).
bool skipPose2D(detail::MrptArchive& ar) {
  const detail::ObjectHeader h = ar.readHeader("a CPose2D");
  if (h.bare != "CPose2D" || h.version > 1) return false;
  ar.skipBytes(h.version == 0 ? 12 : 24, "CPose2D");
  ar.readEndMarker(h);
  return true;
}

/// CObservation2DRangeScan v0–v7 (MRPT's layouts; the payload after the header).
bool skip2DRangeScan(detail::MrptArchive& ar, const detail::ObjectHeader& h) {
  if (h.version > 7) return false;
  ar.read<float>("aperture");
  ar.readBool("rightToLeft");
  ar.read<float>("maxRange");
  readPose3DForSkip(ar);
  if (h.version < 6) detail::readMatrix(ar, 36);  // sensor pose covariance, dropped in v6
  const std::uint64_t at = ar.offset();
  const auto n = ar.read<std::uint32_t>("scan size");
  if (n > (1u << 24)) ar.fail("2D scan size " + std::to_string(n) + " is not plausible", at);
  ar.skipBytes(std::uint64_t(n) * 4, "ranges");
  if (h.version >= 1) ar.skipBytes(n, "validRange");
  if (h.version >= 2) ar.read<float>("stdError");
  if (h.version >= 3) ar.read<std::uint64_t>("timestamp");
  if (h.version >= 4) ar.read<float>("beamAperture");
  if (h.version >= 5) {
    ar.readString("sensorLabel", 4096);
    ar.read<double>("deltaPitch");
  }
  if (h.version >= 7 && ar.readBool("hasIntensity")) ar.skipBytes(std::uint64_t(n) * 4, "intensity");
  return true;
}

/// CActionRobotMovement2D v4–v7 holding raw odometry (the common case); anything else is not
/// stepped over.
bool skipRobotMovement2D(detail::MrptArchive& ar, const detail::ObjectHeader& h) {
  if (h.version < 4 || h.version > 7) return false;
  if (ar.read<std::int32_t>("estimation method") != 0) return false;  // not emOdometry
  if (!skipPose2D(ar)) return false;
  ar.read<std::int32_t>("motion model");
  ar.skipBytes(6 * 4, "Gaussian motion model");
  ar.read<std::int32_t>("particle count");
  ar.skipBytes(4 * 4, "Thrun motion model");
  if (h.version >= 5) ar.skipBytes(2 * 4, "additional std");
  const bool velocities = ar.readBool("hasVelocities");
  if (h.version >= 7) {
    if (velocities) ar.skipBytes(3 * 8, "velocity twist");
  } else {
    ar.skipBytes(2 * 4, "velocities");
  }
  const bool encoders = ar.readBool("hasEncodersInfo");
  if (h.version < 7 || encoders) ar.skipBytes(2 * 4, "encoder ticks");
  if (h.version >= 6) ar.read<std::uint64_t>("timestamp");
  return true;
}

/// CObservationOdometry v0–v2.
bool skipOdometry(detail::MrptArchive& ar, const detail::ObjectHeader& h) {
  if (h.version > 2) return false;
  if (!skipPose2D(ar)) return false;
  ar.readString("sensorLabel", 4096);
  ar.read<std::uint64_t>("timestamp");
  if (h.version >= 1) {
    const bool encoders = ar.readBool("hasEncodersInfo");
    if (encoders || h.version < 2) ar.skipBytes(2 * 4, "encoder ticks");
    const bool velocities = ar.readBool("hasVelocities");
    if (h.version < 2) {
      ar.skipBytes(2 * 4, "velocities");
    } else if (velocities) {
      ar.skipBytes(3 * 8, "velocity twist");
    }
  }
  return true;
}

/// CObservationIMU v1–v3: length-prefixed vectors.
void skipImuVectors(detail::MrptArchive& ar) {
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
void skipImuArrays(detail::MrptArchive& ar) {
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

bool skipImu(detail::MrptArchive& ar, const detail::ObjectHeader& h) {
  if (h.version < 1 || h.version > 4) return false;
  readPose3DForSkip(ar);
  if (h.version == 4) {
    skipImuArrays(ar);
  } else {
    skipImuVectors(ar);
  }
  return true;
}

/// CObservationBearingRange v0–v3 (landmark observations: range, yaw, pitch and an ID each).
bool skipBearingRange(detail::MrptArchive& ar, const detail::ObjectHeader& h) {
  if (h.version > 3) return false;
  ar.skipBytes(h.version >= 3 ? 4 * 4 : 3 * 4, "sensor distances and field of view");
  readPose3DForSkip(ar);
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
      detail::readMatrix(ar, 9);
    }
  }
  if (h.version >= 1) ar.readString("sensorLabel", 4096);
  return true;
}

/// CObservationImage v0–v4 (a camera pose, its intrinsics, one image).
bool skipImageObservation(detail::MrptArchive& ar, const detail::ObjectHeader& h) {
  if (h.version > 4) return false;
  readPose3DForSkip(ar);
  if (h.version >= 4) {
    detail::readTCamera(ar);
  } else {
    detail::readMatrix(ar, 64);  // distortion
    detail::readMatrix(ar, 64);  // intrinsics
  }
  detail::readImage(ar);
  if (h.version >= 1) ar.read<std::uint64_t>("timestamp");
  if (h.version == 2 || h.version == 3) ar.read<double>("focal length");
  if (h.version >= 3) ar.readString("sensorLabel", 4096);
  return true;
}

/// A CObservationComment's payload and end marker into `text`: v0 (text, timestamp; what MRPT
/// up to 2.11.11 writes) or v1 (and the sensor label, from 2.11.12). False, reading nothing, for
/// another version.
bool readComment(detail::MrptArchive& ar, const detail::ObjectHeader& h, std::string& text) {
  if (h.version > 1) return false;
  text = ar.readString("comment text");
  ar.read<std::uint64_t>("comment timestamp");
  if (h.version == 1) ar.readString("comment sensor label", 4096);
  ar.readEndMarker(h);
  return true;
}

}  // namespace

std::shared_ptr<Observation3DRangeScan> RawlogReader::next() {
  if (stop_) return nullptr;
  detail::MrptArchive& ar = impl_->ar;
  auto& open = impl_->open;
  while (true) {
    if (!open.empty() && open.back().remaining == 0) {
      const Container done = open.back();
      open.pop_back();
      // A CRawlog ends with its comment object, then its own end marker.
      if (done.header.bare == "CRawlog") {
        const detail::ObjectHeader c = ar.expectHeader({"CObservationComment"}, "the CRawlog's comment");
        if (!readComment(ar, c, comment_)) {
          ar.fail("CObservationComment: unsupported version " + std::to_string(c.version), c.offset);
        }
      }
      ar.readEndMarker(done.header);
      continue;
    }
    std::optional<detail::ObjectHeader> h = open.empty() ? ar.readHeaderOrEnd() : ar.readHeader("the next object");
    if (!h) return nullptr;  // clean end of file
    if (!open.empty()) --open.back().remaining;
    if (h->is_null) continue;
    if (h->bare == "CObservation3DRangeScan") {
      auto obs = detail::readObservation3DPayload(ar, *h, images_dir_);
      ar.readEndMarker(*h);
      ++observations_read_;
      return obs;
    }
    if (h->bare == "CSensoryFrame" || h->bare == "CActionCollection" || h->bare == "CRawlog") {
      open.push_back({*h, childCount(ar, *h)});
      continue;
    }
    if (h->bare == "CObservationComment" && readComment(ar, *h, comment_)) {
      ++skipped_[h->bare];
      continue;
    }
    // Classes with a known layout are stepped over and counted. A skipper that returns false
    // has read nothing it cannot explain only when it fails before consuming payload; after
    // that a mismatch shows as a missing end marker (a FileError).
    const bool skipped = (h->bare == "CObservation2DRangeScan" && skip2DRangeScan(ar, *h)) ||
                         (h->bare == "CActionRobotMovement2D" && skipRobotMovement2D(ar, *h)) ||
                         (h->bare == "CObservationOdometry" && skipOdometry(ar, *h)) ||
                         (h->bare == "CObservationIMU" && skipImu(ar, *h)) ||
                         (h->bare == "CObservationBearingRange" && skipBearingRange(ar, *h)) ||
                         (h->bare == "CObservationImage" && skipImageObservation(ar, *h));
    if (skipped) {
      ar.readEndMarker(*h);
      ++skipped_[h->bare];
      continue;
    }
    stop_ = RawlogStop{h->name, h->offset, observations_read_, ""};
    stop_->message = path_ + " (byte " + std::to_string(h->offset) + "): stopped at class '" + h->name + "' v" +
                     std::to_string(h->version) + ", which this reader cannot step over (MRPT objects have no length " +
                     "field); " + std::to_string(observations_read_) + " 3D range scans were read before it";
    return nullptr;
  }
}

}  // namespace rangemap::io
