// Image decoding: rangemap's decoder (its libdeflate path for these frames) against OpenCV's
// imgcodecs, in process (decoding speed on the shipped TUM depth frames) and as a fresh process
// decoding one frame (what a command-line run pays to load the codec libraries before its first
// pixel).
#include "BenchData.h"

#include <rangemap/files/ImageFiles.h>

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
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
