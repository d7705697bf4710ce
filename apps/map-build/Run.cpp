#include "Run.h"

#include "Input.h"
#include "Interrupt.h"
#include "MapSet.h"
#include "OutputCommit.h"
#include "PosedFrames.h"
#include "Progress.h"

#include <rangemap/integration/BatchInsert.h>
#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <unistd.h>
#include <variant>

namespace rangemap::app {
namespace {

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

/// Every output into a temporary file, then all renamed into place; false when interrupted.
bool writeOutputs(const MapSet& maps) {
  OutputCommit commit;
  commit.namingOutputs([&] { maps.writeOutputs([&](const std::string& out) { return commit.temporaryFor(out); }); });
  if (interrupted()) {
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
  catchInterrupts();
  FrameCounts counts;
  Progress progress(source->sizeHint(), !config.quiet);
  const auto start = std::chrono::steady_clock::now();
  const ObservationInsertStats totals =
      insertObservations(*maps, posedFrames(*source, config, poses, counts, progress), batchOptions(config));
  progress.finish(counts.read);
  if (interrupted()) {
    std::fprintf(stderr, "map-build: interrupted after %zu frames; no output written, existing files untouched\n", counts.read);
    return 1;
  }
  if (counts.used == 0) {
    std::fprintf(stderr, "map-build: error: %s: %s\n", config.input.c_str(), noFrameUsed(counts, *source).c_str());
    return 1;
  }
  if (!writeOutputs(*maps)) return 1;
  // The summary counts the maps' leaves and memory, a walk of each whole map: only when asked for.
  if (config.quiet && config.stats.empty()) return 0;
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
