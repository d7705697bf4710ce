// VoxelMap insertion beside OctoMap's insertPointCloud on the same real TUM frames, and
// PointCloudMap's voxel down-sampling beside pcl::VoxelGrid on the same cloud.
#include "BenchData.h"

#include <KittiScans.h>

#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/PointCloudMap.h>
#include <rangemap/maps/RenderDepth.h>
#include <rangemap/maps/VoxelMap.h>

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>

using namespace rangemap;

namespace {

// Loaded on first use: every benchmark calls it before its timed loop.
const std::vector<Scan>& frames() { return bench::tumScans(); }

OccupancyOptions options(double res) {
  OccupancyOptions o;
  o.resolution = res;
  return o;
}

void BM_OctoMapInsertPointCloudDiscretized(benchmark::State& state) {
  bench::runOctoMapOnTumFrames(state, double(state.range(0)) / 100.0, true);
}
BENCHMARK(BM_OctoMapInsertPointCloudDiscretized)->Arg(5)->Arg(2)->ArgName("res_cm")->Unit(benchmark::kMillisecond)->Iterations(10);

// Ray casting, one ray per distinct end voxel (the semantics of OctoMap's discretize=true).
void BM_VoxelMapRayCast(benchmark::State& state) {
  const double res = double(state.range(0)) / 100.0;
  const int threads = int(state.range(1));
  std::size_t i = 0;
  frames();
  for (auto _ : state) {
    state.PauseTiming();
    auto map = std::make_unique<VoxelMap>(VoxelMapOptions{options(res), true, false, threads});
    state.ResumeTiming();
    map->insertScan(frames()[i % frames().size()]);
    state.PauseTiming();
    map.reset();
    ++i;
    state.ResumeTiming();
  }
}
BENCHMARK(BM_VoxelMapRayCast)->Args({5, 1})->Args({5, 2})->Args({2, 1})->Args({2, 2})->ArgNames({"res_cm", "threads"})
    ->Unit(benchmark::kMillisecond)->Iterations(10);

void BM_VoxelMapProjective(benchmark::State& state) {
  const double res = double(state.range(0)) / 100.0;
  const int threads = int(state.range(1));
  const Observation3DRangeScan obs = test::tumDepthObservation();
  DepthImageView image;
  image.depth_m = obs.rangeImage.data();
  image.rows = int(obs.rangeImage.rows()), image.cols = int(obs.rangeImage.cols());
  image.fx = obs.cameraParams.fx, image.fy = obs.cameraParams.fy, image.cx = obs.cameraParams.cx, image.cy = obs.cameraParams.cy;
  image.T_map_sensor = Pose3D(1.3, 0.6, 1.5, 0.2, 0.3, 0.1);
  for (auto _ : state) {
    state.PauseTiming();
    auto map = std::make_unique<VoxelMap>(VoxelMapOptions{options(res), true, false, threads});
    state.ResumeTiming();
    map->insertDepthImage(image);
    state.PauseTiming();
    map.reset();
    state.ResumeTiming();
  }
}
BENCHMARK(BM_VoxelMapProjective)->Args({5, 1})->Args({5, 2})->ArgNames({"res_cm", "threads"})->Unit(benchmark::kMillisecond)->Iterations(10);

// One KITTI Velodyne scan (~120 k points, rays up to 80 m) at 0.1 m, from the LiDAR origin, with
// and without OctoMap's discretize (one ray per distinct end voxel).
void BM_OctoMapKitti(benchmark::State& state) {
  const Scan scan = test::kittiVelodyneScan("000094");
  if (scan.points.empty()) return state.SkipWithError("shared KITTI data not found");
  const octomap::Pointcloud cloud = test::toOctomapCloud(scan);
  for (auto _ : state) {
    octomap::OcTree tree(0.1);
    tree.insertPointCloud(cloud, octomap::point3d(0, 0, 0), -1, false, state.range(0) != 0);
    benchmark::DoNotOptimize(tree.size());
  }
}
BENCHMARK(BM_OctoMapKitti)->Arg(0)->Arg(1)->ArgName("discretize")->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_VoxelMapKitti(benchmark::State& state) {
  const Scan scan = test::kittiVelodyneScan("000094");
  if (scan.points.empty()) return state.SkipWithError("shared KITTI data not found");
  for (auto _ : state) {
    VoxelMap map({options(0.1), state.range(0) != 0, false, 2});
    map.insertScan(scan);
    benchmark::DoNotOptimize(map.blockCount());
  }
}
BENCHMARK(BM_VoxelMapKitti)->Arg(0)->Arg(1)->ArgName("discretize")->Unit(benchmark::kMillisecond)->Iterations(5);

// The same scan into the OctoMap-exact octree (OctoMap's tree leaf for leaf, discretize=false):
// long LiDAR rays over the sparse block layout of the scan's bit sets.
void BM_OctreeKitti(benchmark::State& state) {
  const Scan scan = test::kittiVelodyneScan("000094");
  if (scan.points.empty()) return state.SkipWithError("shared KITTI data not found");
  for (auto _ : state) {
    OccupancyOctree map(OctreeOptions{options(0.1), false, int(state.range(0))});
    map.insertScan(scan);
    benchmark::DoNotOptimize(&map);
  }
}
BENCHMARK(BM_OctreeKitti)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->Iterations(3);

// The total bytes of the same map of that KITTI scan (the same rays: discretize off on both
// sides), OctoMap's memoryUsage() beside VoxelMap's, as counters.
void BM_MemoryKitti(benchmark::State& state) {
  const Scan scan = test::kittiVelodyneScan("000094");
  if (scan.points.empty()) return state.SkipWithError("shared KITTI data not found");
  const octomap::Pointcloud cloud = test::toOctomapCloud(scan);
  double octomap_bytes = 0, voxel_bytes = 0;
  for (auto _ : state) {
    octomap::OcTree tree(0.1);
    tree.insertPointCloud(cloud, octomap::point3d(0, 0, 0), -1, false, false);
    VoxelMap map({options(0.1), false, false, 2});
    map.insertScan(scan);
    octomap_bytes = double(tree.memoryUsage());
    voxel_bytes = double(map.memoryUsage());
  }
  state.counters["octomap_MB"] = octomap_bytes / 1e6;
  state.counters["voxelmap_MB"] = voxel_bytes / 1e6;
}
BENCHMARK(BM_MemoryKitti)->Unit(benchmark::kMillisecond)->Iterations(1);

// Box queries on the 10 shipped TUM frames at 5 cm: a 1 m cube around a point of the map through
// forEachOccupiedInBox (only the blocks overlapping the box) against the baseline, a scan of
// every known voxel testing each against the box.
const VoxelMap& tumVoxelMap() {
  static const VoxelMap map = [] {
    VoxelMap m({options(0.05), true, false, 2});
    for (const Scan& s : frames()) m.insertScan(s);
    return m;
  }();
  return map;
}
// A 1 m cube around the middle point of the first frame.
Eigen::AlignedBox3d queryBox() {
  const Scan& s = frames().front();
  const Eigen::Vector3d c = s.points[s.size() / 2].cast<double>();
  return {c.array() - 0.5, c.array() + 0.5};
}

void BM_VoxelMapBoxQueryFullScan(benchmark::State& state) {
  const VoxelMap& map = tumVoxelMap();
  const Eigen::AlignedBox3d kQueryBox = queryBox();
  std::size_t n = 0;
  for (auto _ : state) {
    n = 0;
    map.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) {
      if (!map.isOccupied(v)) return;
      const Eigen::Vector3d c = map.centreOf(i);
      const double h = map.resolution() / 2;
      if ((c.array() + h < kQueryBox.min().array()).any() || (c.array() - h > kQueryBox.max().array()).any()) return;
      ++n;
    });
    benchmark::DoNotOptimize(n);
  }
  state.counters["cells"] = double(n);
}
BENCHMARK(BM_VoxelMapBoxQueryFullScan)->Unit(benchmark::kMillisecond);

void BM_VoxelMapBoxQuery(benchmark::State& state) {
  const VoxelMap& map = tumVoxelMap();
  const Eigen::AlignedBox3d box = queryBox();
  std::size_t n = 0;
  for (auto _ : state) {
    n = 0;
    map.forEachOccupiedInBox(box, [&](const OccupiedCell&) { ++n; });
    benchmark::DoNotOptimize(n);
  }
  state.counters["cells"] = double(n);
}
BENCHMARK(BM_VoxelMapBoxQuery)->Unit(benchmark::kMillisecond);

void BM_PclVoxelGrid(benchmark::State& state) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : frames()[0].points) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::PointCloud<pcl::PointXYZ> out;
  for (auto _ : state) {
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(cloud);
    grid.setLeafSize(0.05f, 0.05f, 0.05f);
    grid.filter(out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["points_out"] = double(out.size());
}
BENCHMARK(BM_PclVoxelGrid)->Unit(benchmark::kMillisecond);

void BM_PointCloudMapVoxelDownsample(benchmark::State& state) {
  PointCloudMapOptions o;
  o.minDistBetweenLaserPoints = 0;
  PointCloudMap full(o);
  full.insertScan(frames()[0]);
  std::size_t n = 0;
  for (auto _ : state) {
    state.PauseTiming();
    PointCloudMap copy = full;
    state.ResumeTiming();
    copy.voxelDownsample(0.05);
    n = copy.size();
  }
  state.counters["points_out"] = double(n);
}
BENCHMARK(BM_PointCloudMapVoxelDownsample)->Unit(benchmark::kMillisecond);

}  // namespace

// Rendering a 640x480 depth image of the 10-frame map at 5 cm from frame 5's camera: the
// voxel-walk renderer beside a loop of per-pixel castRay calls (what a user writes without it).
const VoxelMap& renderMap() {
  static const VoxelMap map = [] {
    VoxelMap m(VoxelMapOptions{options(0.05), true, false, 2});
    for (const Scan& s : frames()) m.insertScan(s);
    return m;
  }();
  return map;
}

void BM_RenderDepthByCastRay(benchmark::State& state) {
  const VoxelMap& map = renderMap();
  const TCamera cam = test::tumDepthCamera();
  const Pose3D pose = test::tumScanSensorPose(5);
  DepthImage depth;
  for (auto _ : state) {
    bench::depthByCastRay(map, cam, pose, depth);
    benchmark::DoNotOptimize(depth.data());
  }
}
BENCHMARK(BM_RenderDepthByCastRay)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_RenderDepth(benchmark::State& state) {
  const VoxelMap& map = renderMap();
  const TCamera cam = test::tumDepthCamera();
  const Pose3D pose = test::tumScanSensorPose(5);
  for (auto _ : state) benchmark::DoNotOptimize(renderDepth(map, cam, pose, -1, int(state.range(0))).data());
}
BENCHMARK(BM_RenderDepth)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->Iterations(5);

BENCHMARK_MAIN();
