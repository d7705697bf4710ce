// The Python module beside the C++ calls it wraps, in one process: an embedded interpreter runs
// the `rangemap` package of this build tree, so both rows see the same machine state. Rows:
// a 640×480 TUM frame inserted from Python and from C++ (same map type, same options, same
// frames), and occupancyAt of 1 M points as one vectorised Python call and as a C++ loop.
#include <DataPaths.h>

#include <rangemap/integration/InsertObservation.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/VoxelMap.h>
#include <rangemap/observation/io/TumRgbdFolder.h>

#include <benchmark/benchmark.h>
#include <pybind11/embed.h>
#include <pybind11/numpy.h>

#include <cmath>
#include <limits>
#include <random>

namespace py = pybind11;
using namespace rangemap;

namespace {

constexpr double kResolution = 0.05;
constexpr int kThreads = 2;
constexpr std::size_t kQueryPoints = 1'000'000;

struct CppFrames {
  std::vector<std::shared_ptr<Observation3DRangeScan>> observations;
  std::vector<Pose3D> poses;
};

const std::string& tumFolder() {
  static const std::string folder = test::projectData("tum_rgbd_fr1_rpy_10").string();
  return folder;
}

const CppFrames& cppFrames() {
  static const CppFrames frames = [] {
    io::TumRgbdOptions options;
    options.colour = false;
    const io::TumRgbdFolder tum(tumFolder(), options);
    const io::Trajectory truth = *tum.groundTruth();
    CppFrames f;
    for (std::size_t k = 0; k < tum.size(); ++k) {
      f.observations.push_back(tum.load(k));
      f.poses.push_back(*truth.at(tum.timestamp(k), 0.1));
    }
    return f;
  }();
  return frames;
}

OccupancyOptions occupancy() {
  OccupancyOptions o;
  o.resolution = kResolution;
  return o;
}

/// The same frames, maps and query points on the Python side, set up once.
py::object& python() {
  static py::object ns = [] {
    py::dict globals;
    globals["folder"] = tumFolder();
    globals["resolution"] = kResolution;
    globals["threads"] = kThreads;
    py::exec(R"(
import numpy as np
import rangemap as rm
tum = rm.io.TumRgbdFolder(folder, rm.io.TumRgbdOptions(colour=False))
truth = tum.groundTruth()
frames = [(tum[k], truth.at(tum.timestamp(k), 0.1)) for k in range(len(tum))]
occupancy = rm.OccupancyOptions(resolution=resolution)
voxel_options = rm.VoxelMapOptions(occupancy=occupancy, threads=threads)
octree_options = rm.OctreeOptions(occupancy=occupancy, threads=threads)

def insert_frame(kind, k):
    m = rm.VoxelMap(voxel_options) if kind == 0 else rm.OccupancyOctree(octree_options)
    obs, pose = frames[k % len(frames)]
    m.insertObservation(obs, pose)

query_map = rm.VoxelMap(voxel_options)
query_map.insertObservations(tum)
)",
             globals);
    return py::object(globals);
  }();
  return ns;
}

template <class Map, class Options>
void insertCpp(benchmark::State& state, const Options& options) {
  const CppFrames& f = cppFrames();
  std::size_t k = 0;
  for (auto _ : state) {
    Map map(options);
    insertObservationInto(map, *f.observations[k % f.observations.size()], &f.poses[k % f.poses.size()]);
    ++k;
  }
}

void BM_CppInsertFrame(benchmark::State& state) {
  if (state.range(0) == 0) {
    insertCpp<VoxelMap>(state, VoxelMapOptions{occupancy(), true, false, kThreads});
  } else {
    insertCpp<OccupancyOctree>(state, OctreeOptions{occupancy(), false, kThreads});
  }
}
BENCHMARK(BM_CppInsertFrame)->Arg(0)->Arg(1)->ArgName("octree")->Unit(benchmark::kMillisecond)->Iterations(20);

void BM_PythonInsertFrame(benchmark::State& state) {
  const py::object insert = python()["insert_frame"];
  const int kind = int(state.range(0));
  int k = 0;
  for (auto _ : state) insert(kind, k++);
}
BENCHMARK(BM_PythonInsertFrame)->Arg(0)->Arg(1)->ArgName("octree")->Unit(benchmark::kMillisecond)->Iterations(20);

/// 1 M points in the box the frames see, the same for both rows.
const std::vector<Eigen::Vector3d>& queryPoints() {
  static const std::vector<Eigen::Vector3d> points = [] {
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> x(-1, 3), y(-2, 2), z(-0.5, 2.5);
    std::vector<Eigen::Vector3d> p(kQueryPoints);
    for (auto& q : p) q = {x(rng), y(rng), z(rng)};
    return p;
  }();
  return points;
}

const VoxelMap& cppQueryMap() {
  static const VoxelMap map = [] {
    VoxelMap m(VoxelMapOptions{occupancy(), true, false, kThreads});
    for (std::size_t k = 0; k < cppFrames().observations.size(); ++k) insertObservationInto(m, *cppFrames().observations[k], &cppFrames().poses[k]);
    return m;
  }();
  return map;
}

void BM_CppOccupancyQueryLoop1M(benchmark::State& state) {
  const VoxelMap& map = cppQueryMap();
  const auto& points = queryPoints();
  std::vector<double> out(points.size());
  for (auto _ : state) {
    for (std::size_t i = 0; i < points.size(); ++i) out[i] = map.occupancyAt(points[i]).value_or(std::numeric_limits<double>::quiet_NaN());
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_CppOccupancyQueryLoop1M)->Unit(benchmark::kMillisecond)->Iterations(10);

void BM_PythonOccupancyQuery1M(benchmark::State& state) {
  const auto& points = queryPoints();
  py::array_t<double> array({py::ssize_t(points.size()), py::ssize_t(3)});
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int k = 0; k < 3; ++k) array.mutable_at(py::ssize_t(i), k) = points[i][k];
  }
  const py::object query = python()["query_map"].attr("occupancyAt");
  const int threads = int(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(query(array, threads).ptr());
}
BENCHMARK(BM_PythonOccupancyQuery1M)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->Iterations(10);

}  // namespace

int main(int argc, char** argv) {
  const py::scoped_interpreter interpreter;
  py::module_::import("sys").attr("path").attr("insert")(0, RANGEMAP_PYTHON_DIR);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
