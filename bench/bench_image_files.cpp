// Image decoding: rangemap's decoder (its libdeflate path for these frames) against OpenCV's
// imgcodecs, in process (decoding speed on the shipped TUM depth frames) and as a fresh process
// decoding one frame (what a command-line run pays to load the codec libraries before its first
// pixel); and TUM frames loaded in order from files that are not in the page cache, with and
// without their reads advised ahead.
#include "BenchData.h"
#include "PageCache.h"

#include <rangemap/files/ImageFiles.h>
#include <rangemap/observation/io/TumRgbdFolder.h>

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {

std::vector<std::string> tumDepthFiles() {
  std::vector<std::string> files;
  for (const auto& name : rangemap::test::tumDepthFrameNames()) {
    files.push_back(rangemap::test::projectData("tum_rgbd_fr1_rpy_10/depth/" + name + ".png").string());
  }
  return files;
}

void BM_DecodeTumDepthOpenCv(benchmark::State& state) {
  const auto files = tumDepthFiles();
  for (auto _ : state) {
    for (const auto& f : files) benchmark::DoNotOptimize(cv::imread(f, cv::IMREAD_UNCHANGED).data);
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(files.size()));
}
BENCHMARK(BM_DecodeTumDepthOpenCv)->Unit(benchmark::kMillisecond);

void BM_DecodeTumDepthRangemap(benchmark::State& state) {
  const auto files = tumDepthFiles();
  for (auto _ : state) {
    for (const auto& f : files) benchmark::DoNotOptimize(rangemap::readImageFile(f, rangemap::ImageMode::unchanged).data);
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(files.size()));
}
BENCHMARK(BM_DecodeTumDepthRangemap)->Unit(benchmark::kMillisecond);

/// The 60 shared TUM frames loaded in order (TumRgbdFolder::load, as map-build's reading stage
/// does) after their PNGs are dropped from the page cache; with `frames_ahead` > 0 each frame's
/// read is advised that many frames before it is loaded (adviseWillLoad, what map-build does).
/// The counter: the share of the PNGs' pages still cached when a pass starts (0: all cold).
void loadColdFramesInOrder(benchmark::State& state, std::size_t frames_ahead) {
  const std::string folder = std::string(RANGEMAP_SHARED_DATA_DIR) + "/tum_rgbd_fr1_rpy";
  if (!std::filesystem::is_directory(folder)) return state.SkipWithError("no shared TUM frames beside the checkout");
  rangemap::io::TumRgbdOptions options;
  options.colour = false;
  const rangemap::io::TumRgbdFolder tum(folder, options);
  std::vector<std::string> files;
  for (std::size_t i = 0; i < tum.size(); ++i) files.push_back(folder + "/" + tum.depthFile(i));
  double resident = 0;
  for (auto _ : state) {
    state.PauseTiming();
    for (const auto& f : files) rangemap::test::dropFromPageCache(f);
    for (const auto& f : files) resident += rangemap::test::pageCacheShare(f) / double(files.size());
    state.ResumeTiming();
    for (std::size_t i = 0; i < std::min(frames_ahead, tum.size()); ++i) tum.adviseWillLoad(i);
    for (std::size_t i = 0; i < tum.size(); ++i) {
      if (frames_ahead > 0) tum.adviseWillLoad(i + frames_ahead);
      benchmark::DoNotOptimize(tum.load(i)->rangeImage.data());
    }
  }
  state.counters["resident_at_start"] = resident / double(state.iterations());
}

void BM_LoadColdTumFrames(benchmark::State& state) { loadColdFramesInOrder(state, 0); }
BENCHMARK(BM_LoadColdTumFrames)->Unit(benchmark::kMillisecond);

void BM_LoadColdTumFramesReadAhead(benchmark::State& state) { loadColdFramesInOrder(state, 8); }
BENCHMARK(BM_LoadColdTumFramesReadAhead)->Unit(benchmark::kMillisecond);

void runProcess(benchmark::State& state, const char* program) {
  const std::string cmd = std::string("'") + program + "' '" + tumDepthFiles().front() + "' > /dev/null 2>&1";
  for (auto _ : state) {
    if (std::system(cmd.c_str()) != 0) return state.SkipWithError("the probe failed");
  }
}

void BM_ProcessDecodingOnePngOpenCv(benchmark::State& state) { runProcess(state, DECODE_PNG_BASELINE); }
BENCHMARK(BM_ProcessDecodingOnePngOpenCv)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(20);

void BM_ProcessDecodingOnePngRangemap(benchmark::State& state) { runProcess(state, DECODE_PNG_RANGEMAP); }
BENCHMARK(BM_ProcessDecodingOnePngRangemap)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(20);

}  // namespace

BENCHMARK_MAIN();
