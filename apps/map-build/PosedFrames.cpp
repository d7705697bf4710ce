#include "PosedFrames.h"

#include "Interrupt.h"

#include <cstdio>

namespace rangemap::app {
namespace {

const char* lookupReason(io::PoseLookup why) {
  switch (why) {
    case io::PoseLookup::before_start: return "no pose: before the trajectory starts";
    case io::PoseLookup::after_end: return "no pose: after the trajectory ends";
    case io::PoseLookup::gap_too_large: return "no pose: gap between poses above --max-gap";
    default: return "no pose";
  }
}

}  // namespace

std::variant<Pose3D, const char*> RobotPoses::of(const Frame& frame, double max_gap) const {
  if (from_frames) {
    if (frame.pose) return *frame.pose;
    return "no pose: before the log's first odometry";
  }
  if (!trajectory) return Pose3D();
  io::PoseLookup why = io::PoseLookup::ok;
  const auto p = trajectory->at(frame.time, max_gap, &why);
  if (p) return *p;
  return lookupReason(why);
}

bool selectedFrame(const MapBuildConfig& c, std::size_t index) {
  if (index < c.first) return false;
  if (c.count > 0 && index >= c.first + c.count * c.every) return false;
  return (index - c.first) % c.every == 0;
}

std::function<std::optional<PosedObservation>()> posedFrames(FrameSource& source, const MapBuildConfig& config,
                                                             const RobotPoses& poses, FrameCounts& counts, Progress& progress,
                                                             std::function<void(const Frame&, const Pose3D&)> used) {
  return [&source, &config, &poses, &counts, &progress, used = std::move(used)]() -> std::optional<PosedObservation> {
    while (!interrupted()) {
      std::optional<Frame> frame = source.next();
      if (!frame) return std::nullopt;
      ++counts.read;
      progress.update(counts.read);
      if (!selectedFrame(config, frame->index)) {
        ++counts.not_selected;
        continue;
      }
      const std::variant<Pose3D, const char*> pose = poses.of(*frame, config.max_gap);
      if (const char* const* why = std::get_if<const char*>(&pose)) {
        ++counts.skipped[*why];
        continue;
      }
      ++counts.used;
      if (used) used(*frame, std::get<Pose3D>(pose));
      return PosedObservation{frame->observation, std::get<Pose3D>(pose), frame->load, frame->world_points, frameLabel(*frame, config.input)};
    }
    return std::nullopt;
  };
}

RobotPoses robotPosesOf(FrameSource& source, const MapBuildConfig& config) {
  RobotPoses out;
  if (config.poses == "odometry") {
    if (source.kind() != "rawlog") throw std::invalid_argument("--poses odometry needs an MRPT rawlog input");
    out.from_frames = true;
    return out;
  }
  if (config.poses.empty() && source.framesCarryPoses()) {
    out.from_frames = true;
    return out;
  }
  out.trajectory = config.poses.empty() ? source.ownPoses() : source.loadPoses(config.poses);
  if (out.trajectory) {
    for (const auto& w : out.trajectory->warnings()) std::fprintf(stderr, "map-build: warning: %s\n", w.c_str());
  } else if (!config.quiet) {
    std::fprintf(stderr, "map-build: no poses given or found: every frame at the identity robot pose\n");
  }
  return out;
}

std::string frameLabel(const Frame& frame, const std::string& input) {
  return frame.place.empty() ? input + ", frame " + std::to_string(frame.index) : frame.place;
}

std::string noFrameUsed(const FrameCounts& counts, const FrameSource& source) {
  std::string out = "no frame could be used (" + std::to_string(counts.read) + " read";
  std::map<std::string, std::size_t> reasons = counts.skipped;
  for (const auto& [reason, n] : source.skipped()) reasons[reason] += n;
  if (counts.not_selected > 0) reasons["not selected by --first/--count/--every"] += counts.not_selected;
  const char* sep = ": ";
  for (const auto& [reason, n] : reasons) {
    out += sep + std::to_string(n) + " " + reason;
    sep = "; ";
  }
  out += ")";
  if (counts.read > 0) return out;
  sep = "; the input holds ";
  for (const auto& [record, n] : source.otherRecords()) {
    out += sep + std::to_string(n) + " " + record;
    sep = ", ";
  }
  return out;
}

BatchInsertOptions batchOptions(const MapBuildConfig& config) {
  BatchInsertOptions batch;
  batch.threads = config.threads;
  batch.cancelled = [] { return interrupted(); };
  if (config.sigma_a > 0 || config.sigma_b > 0) {
    batch.insert.noise = {RangeNoiseModel::Source::depth_quadratic, config.sigma_a, config.sigma_b};
  }
  return batch;
}

}  // namespace rangemap::app
