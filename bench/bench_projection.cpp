// Depth-image projection: rangemap's LUT kernel beside a naive project-and-transform loop on the
// same real 640×480 TUM frame, and the observation memory pool beside plain allocation.
#include "BenchData.h"

#include <rangemap/core/KernelLevel.h>
#include <rangemap/observation/DepthProjection.h>
#include <rangemap/observation/ObservationMemoryPool.h>

#include <benchmark/benchmark.h>
#include <malloc.h>

#include <optional>
#include <vector>

using namespace rangemap;

namespace {

const Pose3D kWorldFromSensor(1.2, 0.6, 1.5, 0.3, -0.2, 0.1);

struct Cloud {
  std::vector<float> x, y, z;
  explicit Cloud(std::size_t n) : x(n), y(n), z(n) {}
};

// What one writes without rangemap: the seed formula per pixel (inverse focal lengths hoisted),
// then the pose as a float rotation and translation, pushed into vectors reserved up front.
void BM_NaiveProjectAndTransform(benchmark::State& state) {
  const auto obs = test::tumDepthObservation();
  const TCamera& cam = obs.cameraParams;
  const float cx = static_cast<float>(cam.cx), cy = static_cast<float>(cam.cy);
  const float inv_fx = static_cast<float>(1.0 / cam.fx), inv_fy = static_cast<float>(1.0 / cam.fy);
  const Eigen::Matrix3f R = kWorldFromSensor.rotation().cast<float>();
  const Eigen::Vector3f t = kWorldFromSensor.translation().cast<float>();
  std::vector<float> x, y, z;
  for (auto _ : state) {
    x.clear(), y.clear(), z.clear();
    x.reserve(640 * 480), y.reserve(640 * 480), z.reserve(640 * 480);
    for (int r = 0; r < obs.rangeImage.rows(); ++r) {
      for (int c = 0; c < obs.rangeImage.cols(); ++c) {
        const float d = obs.rangeImage(r, c);
        if (!(d > 0)) continue;
        const Eigen::Vector3f p(d, (cx - static_cast<float>(c)) * d * inv_fx,
                                (cy - static_cast<float>(r)) * d * inv_fy);
        const Eigen::Vector3f w = R * p + t;
        x.push_back(w.x());
        y.push_back(w.y());
        z.push_back(w.z());
      }
    }
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["points"] = static_cast<double>(x.size());
}
BENCHMARK(BM_NaiveProjectAndTransform)->Unit(benchmark::kMillisecond);

void projectAndTransform(benchmark::State& state, bool use_lut) {
  const auto obs = test::tumDepthObservation();
  Cloud cloud(static_cast<std::size_t>(obs.rangeImage.size()));
  const Eigen::Isometry3f T = kWorldFromSensor.asIsometry().cast<float>();
  std::size_t n = 0;
  for (auto _ : state) {
    n = projectRangeImage(obs.rangeImage, obs.cameraParams, true, use_lut,
                          PointArrays{cloud.x.data(), cloud.y.data(), cloud.z.data()}, &T);
    benchmark::DoNotOptimize(cloud.x.data());
  }
  state.counters["points"] = static_cast<double>(n);
}

void BM_RangemapProjectAndTransform_LUT(benchmark::State& state) { projectAndTransform(state, true); }
BENCHMARK(BM_RangemapProjectAndTransform_LUT)->Unit(benchmark::kMillisecond);

void BM_RangemapProjectAndTransform_NoLUT(benchmark::State& state) { projectAndTransform(state, false); }
BENCHMARK(BM_RangemapProjectAndTransform_NoLUT)->Unit(benchmark::kMillisecond);

// The portable LUT kernel, for machines without AVX-512.
void BM_RangemapProjectAndTransform_LUTScalarKernel(benchmark::State& state) {
  forceKernelLevel(KernelLevel::scalar);
  projectAndTransform(state, true);
  forceKernelLevel(std::nullopt);
}
BENCHMARK(BM_RangemapProjectAndTransform_LUTScalarKernel)->Unit(benchmark::kMillisecond);

// The seed API: sensor-frame points, pixel indices, into the observation's own vectors.
void BM_Project3DPointsFromDepthImage(benchmark::State& state) {
  auto obs = test::tumDepthObservation();
  const bool use_lut = state.range(0) != 0;
  for (auto _ : state) {
    obs.project3DPointsFromDepthImage(use_lut);
    benchmark::DoNotOptimize(obs.points3D_x.data());
  }
  state.counters["points"] = static_cast<double>(obs.points3D_x.size());
}
BENCHMARK(BM_Project3DPointsFromDepthImage)->Arg(1)->Arg(0)->ArgName("lut")->Unit(benchmark::kMillisecond);

// A stream of observations of one sensor: each frame allocates a 640×480 range image and a
// 300 k point cloud, then is dropped. With the pool, buffers (and their faulted-in pages) are
// reused. Without it, what a frame costs is glibc's choice, and it depends on what ran before
// in the random order (a heap with free room hands freed buffers out again; one without maps
// each buffer afresh), so each unpooled case puts glibc in a stated state: its thresholds at
// their dynamic maximum, as map-build sets them (freed buffers stay in the heap and are reused),
// or its free pages handed back to the kernel between frames (malloc_trim, untimed), as a
// process whose heap has no room gets each buffer mapped and faulted in page by page.
void observationLifecycle(benchmark::State& state, bool pooled, bool trim_between_frames) {
  detail::ObservationMemoryPool::setEnabled(pooled);
  for (auto _ : state) {
    {
      Observation3DRangeScan obs;
      obs.rangeImage_setSize(480, 640);
      obs.resizePoints3DVectors(300000);
      benchmark::DoNotOptimize(obs.points3D_x.data());
      benchmark::DoNotOptimize(obs.rangeImage.data());
    }
    if (trim_between_frames) {
      state.PauseTiming();
      malloc_trim(0);
      state.ResumeTiming();
    }
  }
  detail::ObservationMemoryPool::setEnabled(true);
}

void BM_ObservationLifecycle_Pooled(benchmark::State& state) { observationLifecycle(state, true, false); }
BENCHMARK(BM_ObservationLifecycle_Pooled)->Unit(benchmark::kMicrosecond);

void BM_ObservationLifecycle_Unpooled(benchmark::State& state) {
  const bool heap_reused = state.range(0) != 0;
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
  observationLifecycle(state, false, !heap_reused);
}
BENCHMARK(BM_ObservationLifecycle_Unpooled)->Arg(0)->Arg(1)->ArgName("heap_reused")->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
