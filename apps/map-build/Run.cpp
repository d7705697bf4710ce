#include "Run.h"

#include "Input.h"
#include "MapSet.h"
#include "Progress.h"

#include <rangemap/integration/BatchInsert.h>
#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <unistd.h>
#include <variant>

namespace rangemap::app {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void onSignal(int) { g_interrupted = 1; }

/// Outputs are written beside their final names, then renamed together at the end, with the
/// signals blocked; a failure or an interrupt before that removes the temporaries and leaves
/// every existing output as it was.
class OutputCommit {
 public:
  std::string temporaryFor(const std::string& out) {
    const std::string tmp = out + ".map-build-" + std::to_string(::getpid()) + ".tmp";
    pending_.push_back({tmp, out});
    return tmp;
  }
  void commit() {
    sigset_t block, old;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    sigprocmask(SIG_BLOCK, &block, &old);
    for (const auto& [tmp, out] : pending_) {
      std::error_code ec;
      std::filesystem::rename(tmp, out, ec);
      if (ec) {
        sigprocmask(SIG_SETMASK, &old, nullptr);
        throw FileError(out, "cannot move the finished map into place: " + ec.message());
      }
    }
    pending_.clear();
    sigprocmask(SIG_SETMASK, &old, nullptr);
  }
  ~OutputCommit() {
    for (const auto& [tmp, out] : pending_) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
    }
  }

 private:
  std::vector<std::pair<std::string, std::string>> pending_;
};

struct FrameCounts {
  std::size_t read = 0, used = 0, not_selected = 0;
  std::map<std::string, std::size_t> skipped;
};

const char* lookupReason(io::PoseLookup why) {
  switch (why) {
    case io::PoseLookup::before_start: return "no pose: before the trajectory starts";
    case io::PoseLookup::after_end: return "no pose: after the trajectory ends";
    case io::PoseLookup::gap_too_large: return "no pose: gap between poses above --max-gap";
    default: return "no pose";
  }
}

bool selected(const MapBuildConfig& c, std::size_t index) {
  if (index < c.first) return false;
  if (c.count > 0 && index >= c.first + c.count * c.every) return false;
  return (index - c.first) % c.every == 0;
}

void printInfo(const nlohmann::json& info, bool json) {
  if (json) {
    std::cout << info.dump(2) << "\n";
    return;
  }
  for (const auto& [key, value] : info.items()) std::cout << key << ": " << (value.is_string() ? value.get<std::string>() : value.dump()) << "\n";
}

void printSummary(const nlohmann::json& s) {
  const auto& f = s["frames"];
  std::fprintf(stderr, "map-build: %zu frames used of %zu read in %.2f s (%.1f frames/s)\n", f["used"].get<std::size_t>(),
               f["read"].get<std::size_t>(), s["seconds"].get<double>(), s["frames_per_second"].get<double>());
  for (const auto& [reason, n] : f["skipped"].items()) std::fprintf(stderr, "  skipped %zu: %s\n", n.get<std::size_t>(), reason.c_str());
  const auto& p = s["points"];
  std::fprintf(stderr, "  points: %zu inserted, %zu invalid (zero, NaN, inf), %zu outside --bbox\n", p["inserted"].get<std::size_t>(),
               p["invalid"].get<std::size_t>(), p["outside_bbox"].get<std::size_t>());
  for (const auto& [name, m] : s["maps"].items()) {
    std::fprintf(stderr, "  %s: %s\n", name.c_str(), m.dump().c_str());
  }
  for (const auto& out : s["outputs"]) std::fprintf(stderr, "  wrote %s\n", out.get<std::string>().c_str());
}

/// The frames to insert, one at a time: read, selected by --first/--count/--every, posed by the
/// trajectory (frames it cannot pose are counted by reason and skipped).
/// Where frames get their robot poses: a trajectory, the frames themselves (odometry, simplemap
/// keyframes), or nowhere (the identity).
struct RobotPoses {
  std::optional<io::Trajectory> trajectory;
  bool from_frames = false;

  /// The frame's robot pose, or the reason it has none.
  std::variant<Pose3D, const char*> of(const Frame& frame, double max_gap) const {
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
};

std::function<std::optional<PosedObservation>()> posedFrames(FrameSource& source, const MapBuildConfig& config,
                                                             const RobotPoses& poses, FrameCounts& counts,
                                                             Progress& progress) {
  return [&]() -> std::optional<PosedObservation> {
    while (!g_interrupted) {
      std::optional<Frame> frame = source.next();
      if (!frame) return std::nullopt;
      ++counts.read;
      progress.update(counts.read);
      if (!selected(config, frame->index)) {
        ++counts.not_selected;
        continue;
      }
      const std::variant<Pose3D, const char*> pose = poses.of(*frame, config.max_gap);
      if (const char* const* why = std::get_if<const char*>(&pose)) {
        ++counts.skipped[*why];
        continue;
      }
      ++counts.used;
      return PosedObservation{frame->observation, std::get<Pose3D>(pose), frame->load};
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

BatchInsertOptions batchOptions(const MapBuildConfig& config) {
  BatchInsertOptions batch;
  batch.threads = config.threads;
  batch.cancelled = [] { return g_interrupted != 0; };
  if (config.sigma_a > 0 || config.sigma_b > 0) {
    batch.insert.noise = {RangeNoiseModel::Source::depth_quadratic, config.sigma_a, config.sigma_b};
  }
  return batch;
}

/// Every output into a temporary file, then all renamed into place; false when interrupted.
bool writeOutputs(const MapSet& maps) {
  OutputCommit commit;
  maps.writeOutputs([&](const std::string& out) { return commit.temporaryFor(out); });
  if (g_interrupted) {
    std::fprintf(stderr, "map-build: interrupted while writing; existing files untouched\n");
    return false;
  }
  commit.commit();
  return true;
}

nlohmann::json runSummary(const MapBuildConfig& config, const FrameSource& source, const FrameCounts& counts,
                          const ObservationInsertStats& totals, const MapSet& maps, double seconds) {
  return {{"input", config.input},
          {"input_format", source.kind()},
          {"frames", {{"read", counts.read}, {"used", counts.used}, {"not_selected", counts.not_selected}, {"skipped", counts.skipped}}},
          {"points", {{"inserted", totals.scan.points}, {"invalid", totals.scan.invalid}, {"outside_bbox", maps.outsideBox()}}},
          {"free_rays", totals.scan.free_rays},
          {"maps", maps.summary()},
          {"outputs", config.outputs},
          {"seconds", seconds},
          {"frames_per_second", seconds > 0 ? double(counts.used) / seconds : 0.0},
          {"config", config.toJson()}};
}

}  // namespace

int run(const MapBuildConfig& config) {
  std::unique_ptr<FrameSource> source = openInput(config);
  if (config.info) {
    printInfo(source->describe(), config.json);
    return 0;
  }
  std::optional<MapSet> maps;
  RobotPoses poses;
  try {
    maps.emplace(config);
    poses = robotPosesOf(*source, config);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "map-build: usage error: %s\n", e.what());
    return 2;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  FrameCounts counts;
  Progress progress(source->sizeHint(), !config.quiet);
  const auto start = std::chrono::steady_clock::now();
  const ObservationInsertStats totals =
      insertObservations(*maps, posedFrames(*source, config, poses, counts, progress), batchOptions(config));
  progress.finish(counts.read);
  if (g_interrupted) {
    std::fprintf(stderr, "map-build: interrupted after %zu frames; no output written, existing files untouched\n", counts.read);
    return 1;
  }
  if (counts.used == 0) {
    std::fprintf(stderr, "map-build: error: %s: no frame could be used (%zu read)\n", config.input.c_str(), counts.read);
    return 1;
  }
  if (!writeOutputs(*maps)) return 1;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (const auto& [reason, n] : source->skipped()) counts.skipped[reason] += n;
  const nlohmann::json summary = runSummary(config, *source, counts, totals, *maps, seconds);
  if (!config.stats.empty()) {
    const std::string text = summary.dump(2) + "\n";
    writeFileAtomically(config.stats, std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  }
  if (!config.quiet) printSummary(summary);
  return 0;
}

}  // namespace rangemap::app
