#include <rangemap/observation/io/RawlogReader.h>

#include "MrptArchive.h"
#include "MrptClasses.h"
#include "MrptMotion.h"
#include "MrptObservations.h"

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

/// The robot's pose by dead reckoning (RawlogEntry::odometry).
class DeadReckoning {
 public:
  void addIncrement(const Pose3D& increment) { pose_ = pose_.value_or(Pose3D()) + increment; }
  void addAbsolute(const Pose3D& reading) {
    if (!pose_) {
      pose_ = reading;
    } else if (last_reading_) {
      pose_ = *pose_ + (reading - *last_reading_);
    }
    last_reading_ = reading;
  }
  const std::optional<Pose3D>& pose() const { return pose_; }

 private:
  std::optional<Pose3D> pose_;
  std::optional<Pose3D> last_reading_;
};

struct RawlogReader::Impl {
  CompressedInputFile in;
  detail::MrptArchive ar;
  std::vector<Container> open;
  DeadReckoning odometry;
  explicit Impl(const std::string& path) : in(path), ar(in) {}
};

RawlogReader::RawlogReader(const std::string& path)
    : impl_(std::make_unique<Impl>(path)), path_(path), images_dir_(detectImagesDirectory(path)) {}

RawlogReader::~RawlogReader() = default;

namespace {

/// Reads the end of the innermost container, all of whose objects were read. A CRawlog ends
/// with its comment object, then its own end marker.
void closeContainer(detail::MrptArchive& ar, std::vector<Container>& open, std::string& comment) {
  const Container done = open.back();
  open.pop_back();
  if (done.header.bare == "CRawlog") {
    const detail::ObjectHeader c = ar.expectHeader({"CObservationComment"}, "the CRawlog's comment");
    if (!detail::readComment(ar, c, comment)) {
      ar.fail("CObservationComment: unsupported version " + std::to_string(c.version), c.offset);
    }
  }
  ar.readEndMarker(done.header);
}

RawlogStop stopAt(const std::string& path, const detail::ObjectHeader& h, std::size_t observations_read) {
  RawlogStop stop{h.name, h.offset, observations_read, ""};
  stop.message = path + " (byte " + std::to_string(h.offset) + "): stopped at class '" + h.name + "' v" +
                 std::to_string(h.version) + ", which this reader cannot step over (MRPT objects have no length " +
                 "field); " + std::to_string(observations_read) + " observations were read before it";
  return stop;
}

/// Odometry objects move the dead reckoning; false for another class.
bool readOdometryObject(detail::MrptArchive& ar, const detail::ObjectHeader& h, DeadReckoning& odometry) {
  if (h.bare == "CActionRobotMovement2D") {
    odometry.addIncrement(detail::readRobotMovement2D(ar, h));
  } else if (h.bare == "CActionRobotMovement3D") {
    odometry.addIncrement(detail::readRobotMovement3D(ar, h));
  } else if (h.bare == "CObservationOdometry") {
    odometry.addAbsolute(detail::readOdometry(ar, h));
  } else {
    return false;
  }
  ar.readEndMarker(h);
  if (!odometry.pose()->translation().allFinite()) ar.fail(h.name + ": the dead-reckoned pose is no longer finite", h.offset);
  return true;
}

}  // namespace

std::shared_ptr<Observation3DRangeScan> RawlogReader::next() {
  std::optional<RawlogEntry> e = read(true);
  return e ? std::get<std::shared_ptr<Observation3DRangeScan>>(e->observation) : nullptr;
}

std::optional<RawlogEntry> RawlogReader::nextEntry() { return read(false); }

std::optional<RawlogEntry> RawlogReader::read(bool only_3d_scans) {
  if (stop_) return std::nullopt;
  detail::MrptArchive& ar = impl_->ar;
  auto& open = impl_->open;
  while (true) {
    if (!open.empty() && open.back().remaining == 0) {
      closeContainer(ar, open, comment_);
      continue;
    }
    std::optional<detail::ObjectHeader> h = open.empty() ? ar.readHeaderOrEnd() : ar.readHeader("the next object");
    if (!h) return std::nullopt;  // clean end of file
    if (!open.empty()) --open.back().remaining;
    if (h->is_null) continue;
    if (auto obs = detail::readMapObservation(ar, *h, images_dir_)) {
      if (only_3d_scans && !std::holds_alternative<std::shared_ptr<Observation3DRangeScan>>(*obs)) {
        ++skipped_[h->bare];
        continue;
      }
      ++observations_read_;
      return RawlogEntry{std::move(*obs), impl_->odometry.pose()};
    }
    if (readOdometryObject(ar, *h, impl_->odometry)) {
      ++skipped_[h->bare];
      continue;
    }
    if (h->bare == "CSensoryFrame" || h->bare == "CActionCollection" || h->bare == "CRawlog") {
      open.push_back({*h, detail::containerSize(ar, *h)});
      continue;
    }
    if (detail::skipKnownObject(ar, *h, comment_)) {
      ++skipped_[h->bare];
      continue;
    }
    stop_ = stopAt(path_, *h, observations_read_);
    return std::nullopt;
  }
}

}  // namespace rangemap::io
