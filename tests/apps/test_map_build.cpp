// End-to-end tests: they run the built map-build binary on real data and check its outputs with
// the libraries that own the formats (OctoMap, PCL) and with TUM's own projection formula.
#include "MapBuildRunner.h"

#include <OctoMapClouds.h>
#include <TestData.h>
#include <rangemap/files/AtomicFile.h>
#include <rangemap/integration/ScanBuilder.h>
#include <rangemap/observation/io/KittiSequence.h>
#include <rangemap/observation/io/TumRgbdFolder.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>
#include <octomap/ScanGraph.h>
#include <opencv2/imgcodecs.hpp>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <csignal>
#include <fstream>
#include <random>
#include <span>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>
#include <unordered_map>
#include <unordered_set>

using namespace rangemap;
using namespace rangemap::test;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

/// A hash grid for nearest-neighbour distances between clouds.
class Grid {
 public:
  Grid(const std::vector<Eigen::Vector3d>& pts, double cell) : pts_(pts), cell_(cell) {
    for (std::size_t i = 0; i < pts.size(); ++i) map_.emplace(key(pts[i], 0, 0, 0), i);
  }
  double nearest(const Eigen::Vector3d& p) const {
    double best = 1e9;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto [lo, hi] = map_.equal_range(key(p, dx, dy, dz));
          for (auto it = lo; it != hi; ++it) best = std::min(best, (pts_[it->second] - p).norm());
        }
    return best;
  }

 private:
  std::int64_t key(const Eigen::Vector3d& p, int dx, int dy, int dz) const {
    const auto c = (p / cell_).array().floor().cast<std::int64_t>();
    return ((c.x() + dx) * 73856093) ^ ((c.y() + dy) * 19349663) ^ ((c.z() + dz) * 83492791);
  }
  std::vector<Eigen::Vector3d> pts_;
  double cell_;
  std::unordered_multimap<std::int64_t, std::size_t> map_;
};


/// The map's cloud and TUM's own cloud (p_world = T_world_cam · K⁻¹·[u v 1]ᵀ·d, every pixel of
/// every frame) coincide within one voxel: every map point has a TUM point in its voxel or a
/// neighbouring one. The other way round, occupancy can clear a voxel that one frame hit and
/// others saw through, so at least `min_covered` of TUM's sampled points have a map point near.
void expectTumFormulaCloud(const std::string& folder_path, const std::vector<Eigen::Vector3d>& map_points, double res,
                           double min_covered) {
  const io::TumRgbdFolder folder(folder_path);
  const io::Trajectory gt = *folder.groundTruth();
  const TCamera& K = folder.camera();
  auto voxel = [&](const Eigen::Vector3d& p) { return (p / res).array().floor().cast<std::int64_t>().eval(); };
  auto pack = [](const Eigen::Array<std::int64_t, 3, 1>& v) { return (v.x() * 73856093) ^ (v.y() * 19349663) ^ (v.z() * 83492791); };
  std::unordered_set<std::int64_t> tum_voxels;
  std::vector<Eigen::Vector3d> tum_sample;
  for (std::size_t f = 0; f < folder.size(); ++f) {
    const auto obs = folder.load(f);
    const auto T = gt.at(folder.timestamp(f), 0.1);
    ASSERT_TRUE(T.has_value());
    for (int r = 0; r < 480; ++r) {
      for (int c = 0; c < 640; ++c) {
        const double d = obs->rangeImage(r, c);
        if (!(d > 0)) continue;
        const Eigen::Vector3d p = T->composePoint({(c - K.cx) * d / K.fx, (r - K.cy) * d / K.fy, d});
        tum_voxels.insert(pack(voxel(p)));
        if (r % 37 == 5 && c % 41 == 5 && f % 3 == 0) tum_sample.push_back(p);
      }
    }
  }
  std::size_t near_tum = 0;
  for (const auto& m : map_points) {
    bool found = false;
    for (int dx = -1; dx <= 1 && !found; ++dx)
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dz = -1; dz <= 1 && !found; ++dz) found = tum_voxels.count(pack(voxel(m) + Eigen::Array<std::int64_t, 3, 1>(dx, dy, dz)));
    near_tum += found;
  }
  ASSERT_GT(map_points.size(), 1000u);
  EXPECT_EQ(near_tum, map_points.size());
  const Grid grid(map_points, res);
  std::size_t covered = 0;
  for (const auto& p : tum_sample) covered += grid.nearest(p) <= res * std::sqrt(3.0) / 2 + 1e-6;
  EXPECT_GE(double(covered), min_covered * double(tum_sample.size())) << covered << " of " << tum_sample.size();
}

}  // namespace

TEST(MapBuild, TumSampleToBtOtPcdPngReadBackByTheirOwners) {
  TempDir dir;
  const auto r = mapBuild({shippedTum(), "-o", dir.str("m.bt"), "-o", dir.str("m.ot"), "-o", dir.str("m.pcd"), "-o",
                           dir.str("m.png"), "--stats", dir.str("stats.json")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("10 frames used of 10 read"));
  octomap::OcTree bt(0.05);
  ASSERT_TRUE(bt.readBinary(dir.str("m.bt")));
  EXPECT_GT(bt.getNumLeafNodes(), 1000u);
  std::unique_ptr<octomap::AbstractOcTree> ot(octomap::AbstractOcTree::read(dir.str("m.ot")));
  ASSERT_NE(dynamic_cast<octomap::OcTree*>(ot.get()), nullptr);
  expectTumFormulaCloud(shippedTum(), loadPcd(dir.str("m.pcd")), 0.05, 0.97);
  EXPECT_TRUE(fs::file_size(dir.str("m.png")) > 1000);
  const std::string stats = readAll(dir.str("stats.json"));
  EXPECT_THAT(stats, HasSubstr("\"frames_per_second\""));
  EXPECT_THAT(stats, HasSubstr("\"resolution\": 0.05"));
}

// --insertion projective reaches the voxel map: its occupied voxels lie on TUM's own formula
// cloud, and the map differs from the ray-cast one.
TEST(MapBuild, ProjectiveInsertionOfTheTumSample) {
  TempDir dir;
  const auto p = mapBuild({shippedTum(), "--insertion", "projective", "-o", dir.str("p.pcd"), "-o", dir.str("p.bt")});
  ASSERT_EQ(p.code, 0) << p.err;
  const auto r = mapBuild({shippedTum(), "-o", dir.str("r.bt")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(readAll(dir.str("p.bt")), readAll(dir.str("r.bt")));
  octomap::OcTree bt(0.05);
  ASSERT_TRUE(bt.readBinary(dir.str("p.bt")));
  EXPECT_GT(bt.getNumLeafNodes(), 1000u);
  expectTumFormulaCloud(shippedTum(), loadPcd(dir.str("p.pcd")), 0.05, 0.5);
}

TEST(MapBuild, SharedTumSixtyFramesMatchTumsFormula) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "tum_rgbd_fr1_rpy");
  TempDir dir;
  const auto r = mapBuild({path.string(), "-o", dir.str("m.pcd"), "-o", dir.str("m.bt"), "--threads", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("60 frames used of 60 read"));
  expectTumFormulaCloud(path.string(), loadPcd(dir.str("m.pcd")), 0.05, 0.85);
}

// --octomap-exact .ot equals inserting the same frames with octomap::OcTree::insertPointCloud.
TEST(MapBuild, OctomapExactEqualsInsertPointCloud) {
  TempDir dir;
  const auto r = mapBuild({shippedTum(), "--octomap-exact", "--count", "4", "--max-range", "2.5", "-o", dir.str("m.ot")});
  ASSERT_EQ(r.code, 0) << r.err;
  std::unique_ptr<octomap::AbstractOcTree> read(octomap::AbstractOcTree::read(dir.str("m.ot")));
  auto* ours = dynamic_cast<octomap::OcTree*>(read.get());
  ASSERT_NE(ours, nullptr);

  const io::TumRgbdFolder folder(shippedTum());
  const io::Trajectory gt = *folder.groundTruth();
  octomap::OcTree reference(0.05);
  for (std::size_t f = 0; f < 4; ++f) {
    Scan scan;
    buildScan(*folder.load(f), *gt.at(folder.timestamp(f), 0.1), Eigen::Vector3d::Zero(), {}, {}, scan);
    reference.insertPointCloud(test::toOctomapCloud(scan), test::octomapOrigin(scan), 2.5, false, false);
  }
  ASSERT_EQ(ours->size(), reference.size());
  std::size_t n = 0;
  for (auto it = reference.begin_leafs(), end = reference.end_leafs(); it != end; ++it, ++n) {
    const octomap::OcTreeNode* node = ours->search(it.getKey(), it.getDepth());
    ASSERT_NE(node, nullptr);
    ASSERT_EQ(node->getLogOdds(), it->getLogOdds());
  }
  EXPECT_GT(n, 5000u);
}

namespace {

/// The tree OctoMap builds from the plain pipeline a careful user writes, with no rangemap code
/// in it: TUM's formula p_world = T_world_cam · K⁻¹·[u v 1]ᵀ·d in double precision, each point
/// rounded once to float, handed to insertPointCloud from the camera position.
void insertPlainPipeline(const std::string& folder_path, octomap::OcTree& tree) {
  const io::TumRgbdFolder folder(folder_path);
  const io::Trajectory gt = *folder.groundTruth();
  const TCamera& K = folder.camera();
  for (std::size_t f = 0; f < folder.size(); ++f) {
    const cv::Mat raw = cv::imread((fs::path(folder_path) / folder.depthFile(f)).string(), cv::IMREAD_ANYDEPTH);
    ASSERT_EQ(raw.type(), CV_16UC1);
    const auto T = gt.at(folder.timestamp(f), 0.1);
    if (!T) continue;  // as map-build: frames without a pose are skipped
    octomap::Pointcloud cloud;
    for (int v = 0; v < raw.rows; ++v) {
      for (int u = 0; u < raw.cols; ++u) {
        const double d = raw.at<std::uint16_t>(v, u) / 5000.0;
        if (d <= 0) continue;
        const Eigen::Vector3d p = T->composePoint({(u - K.cx) * d / K.fx, (v - K.cy) * d / K.fy, d});
        cloud.push_back(float(p.x()), float(p.y()), float(p.z()));
      }
    }
    const Eigen::Vector3d o = T->translation();
    tree.insertPointCloud(cloud, octomap::point3d(float(o.x()), float(o.y()), float(o.z())), -1, false, false);
  }
}

/// map-build --octomap-exact's tree equals the plain pipeline's: every leaf, every log-odds.
void expectOctomapExactEqualsThePlainPipeline(const std::string& folder, double res, std::size_t min_leaves) {
  SCOPED_TRACE(std::to_string(res) + " m");
  TempDir dir;
  // .ot: the full log-odds (a .bt keeps only the maximum-likelihood state).
  const auto r = mapBuild({folder, "--octomap-exact", "--resolution", std::to_string(res), "-q", "-o", dir.str("m.ot")});
  ASSERT_EQ(r.code, 0) << r.err;
  std::unique_ptr<octomap::AbstractOcTree> read(octomap::AbstractOcTree::read(dir.str("m.ot")));
  const auto* ours = dynamic_cast<octomap::OcTree*>(read.get());
  ASSERT_NE(ours, nullptr);
  octomap::OcTree plain(res);
  insertPlainPipeline(folder, plain);
  std::size_t differing = 0, n = 0;
  for (auto it = plain.begin_leafs(), end = plain.end_leafs(); it != end; ++it, ++n) {
    const octomap::OcTreeNode* node = ours->search(it.getKey(), it.getDepth());
    differing += !node || node->getLogOdds() != it->getLogOdds();
  }
  EXPECT_GT(n, min_leaves);
  EXPECT_EQ(differing, 0u) << "of " << n << " leaves";
  EXPECT_EQ(ours->getNumLeafNodes(), plain.getNumLeafNodes());
}

}  // namespace

// --octomap-exact computes every end point in double precision from the depth image's integer
// units (the depth as count / 5000, as raw / 5000.0 gives it) and rounds it once, so its tree is
// exactly the plain pipeline's at any resolution: its points are the pipeline's bit for bit
// (test_exact_points). With float kernels 1 of 41,575 occupied leaves differed at 5 cm; with
// depths beyond ~3 m taken from the float image, 3 of 1.5 M leaves at 2 cm (now none, checked
// once: 80 s).
TEST(MapBuild, OctomapExactEqualsThePlainPipeline) {
  expectOctomapExactEqualsThePlainPipeline(shippedTum(), 0.05, 9000);
}

TEST(MapBuild, OctomapExactEqualsThePlainPipelineOnSixtyFrames) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "tum_rgbd_fr1_rpy");
  expectOctomapExactEqualsThePlainPipeline(path.string(), 0.05, 100000);
}

TEST(MapBuild, KittiScansOverlapThroughTheirPoses) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "kitti_odometry_00_excerpt/sequences/00");
  TempDir dir;
  for (int k = 0; k < 2; ++k) {
    const auto r = mapBuild({path.string(), "--first", std::to_string(k), "--count", "1", "--map", "points", "--resolution",
                             "0.02", "-o", dir.str("s" + std::to_string(k) + ".pcd")});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const auto a = loadPcd(dir.str("s0.pcd")), b = loadPcd(dir.str("s1.pcd"));
  const Grid grid(a, 0.5);
  std::vector<double> d;
  for (std::size_t i = 0; i < b.size(); i += 5) d.push_back(grid.nearest(b[i]));
  std::nth_element(d.begin(), d.begin() + long(d.size() / 2), d.end());
  EXPECT_LT(d[d.size() / 2], 0.05);
  // And the whole excerpt into one map.
  const auto all = mapBuild({path.string(), "-o", dir.str("all.pcd"), "--resolution", "0.1"});
  EXPECT_EQ(all.code, 0) << all.err;
  EXPECT_THAT(all.err, HasSubstr("4 frames used of 4 read"));
}

TEST(MapBuild, UsageErrorsExitTwo) {
  EXPECT_EQ(mapBuild({}).code, 2);
  EXPECT_EQ(mapBuild({shippedTum()}).code, 2);  // no output
  EXPECT_EQ(mapBuild({shippedTum(), "-o", "x.foo"}).code, 2);
  EXPECT_EQ(mapBuild({shippedTum(), "-o", "x.bt", "--no-such-option"}).code, 2);
  EXPECT_EQ(mapBuild({shippedTum(), "-o", "x.bt", "--resolution", "-1"}).code, 2);
  EXPECT_EQ(mapBuild({shippedTum(), "-o", "x.bt", "--octomap-exact", "--sensor-model", "range"}).code, 2);
  EXPECT_EQ(mapBuild({shippedTum(), "-o", "x.bt", "--insertion", "projective", "--octomap-exact"}).code, 2);
  EXPECT_EQ(mapBuild({shippedTum(), "-o", "x.pcd", "--insertion", "projective", "--map", "points"}).code, 2);
  EXPECT_EQ(mapBuild({shippedTum(), "-o", "x.bt", "--insertion", "sideways"}).code, 2);
}

// Every number option refuses NaN and infinities, which comparisons alone let through (a NaN
// --depth-factor or --bbox gave an empty map and exit 0), and an inverted --bbox; the error names
// the option and what it takes.
TEST(MapBuild, NumberOptionsRefuseNaNInfinityAndInvertedBoxes) {
  TempDir dir;
  const std::vector<std::pair<std::vector<std::string>, std::string>> refused = {
      {{"--depth-factor", "nan"}, "--depth-factor: 'nan' is not a finite number > 0"},
      {{"--sigma-a", "nan"}, "--sigma-a: 'nan' is not a finite number >= 0"},
      {{"--sigma-b", "-inf"}, "--sigma-b: '-inf' is not a finite number >= 0"},
      {{"--max-gap", "nan"}, "--max-gap: 'nan' is not a finite number > 0"},
      {{"--max-range", "inf"}, "--max-range: 'inf' is not a finite range"},
      {{"--resolution", "nan"}, "--resolution: 'nan' is not a voxel edge from 0.0001 to 100 m"},
      {{"--resolution", "0.05m"}, "--resolution: '0.05m' is not"},
      {{"--prob-hit", "1"}, "--prob-hit: '1' is not a probability above 0.5 and below 1"},
      {{"--clamp-min", "nan"}, "--clamp-min: 'nan' is not a probability"},
      {{"--every", "0"}, "--every: '0' is not a whole number >= 1"},
      {{"--intrinsics", "525", "nan", "319.5", "239.5"}, "--intrinsics: 'nan' is not a finite number"},
      {{"--bbox", "0", "0", "nan", "1", "1", "1"}, "--bbox: 'nan' is not a finite coordinate"},
      {{"--bbox", "0", "0", "2", "1", "1", "1"}, "--bbox: each minimum must be below its maximum"},
  };
  for (const auto& [options, message] : refused) {
    std::vector<std::string> args{shippedTum(), "-o", dir.str("m.bt")};
    args.insert(args.end(), options.begin(), options.end());
    const auto r = mapBuild(args);
    EXPECT_EQ(r.code, 2) << options.front() << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(message)) << options.front();
  }
  EXPECT_FALSE(std::filesystem::exists(dir.str("m.bt")));
  // The same checks hold for values from a config file.
  std::ofstream(dir.str("c.json")) << R"({"depth-factor": "nan"})";
  const auto from_file = mapBuild({shippedTum(), "--config", dir.str("c.json"), "-o", dir.str("m.bt")});
  EXPECT_EQ(from_file.code, 2) << from_file.err;
  EXPECT_THAT(from_file.err, HasSubstr("--depth-factor: 'nan' is not a finite number > 0"));
  const auto fine =
      mapBuild({shippedTum(), "--every", "2", "--bbox", "-9", "-9", "-9", "9", "9", "9", "--sigma-a", "+0.01", "-o", dir.str("m.bt")});
  EXPECT_EQ(fine.code, 0) << fine.err;
  EXPECT_EQ(mapBuild({"--help"}).code, 0);
  EXPECT_EQ(mapBuild({"--version"}).code, 0);
}

TEST(MapBuild, MissingOrCorruptInputExitsOneAndKeepsExistingOutputs) {
  TempDir dir;
  const std::string out = dir.str("keep.bt");
  std::ofstream(out) << "an older map";
  auto r = mapBuild({dir.str("nowhere"), "-o", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr(dir.str("nowhere")));
  // A TUM folder whose depth.txt has a bad line: the message names the file and the line.
  fs::create_directories(dir.path() / "rgbd_dataset_freiburg1_bad");
  std::ofstream(dir.str("rgbd_dataset_freiburg1_bad/depth.txt")) << "# depth\n1305031229.5 depth/a.png\nabc depth/b.png\n";
  r = mapBuild({dir.str("rgbd_dataset_freiburg1_bad"), "-o", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("depth.txt:3"));
  // A listed depth image that is not there.
  std::ofstream(dir.str("rgbd_dataset_freiburg1_bad/depth.txt")) << "1305031229.5 depth/a.png\n";
  r = mapBuild({dir.str("rgbd_dataset_freiburg1_bad"), "-o", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("depth/a.png"));
  EXPECT_EQ(readAll(out), "an older map");
  // No temporary files are left behind.
  for (const auto& e : fs::directory_iterator(dir.path())) EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}


TEST(MapBuild, SigintLeavesNoPartialOutput) {
  TempDir dir;
  const std::string out = dir.str("slow.ot");
  // 20000 frames of exact insertion at 1 cm: hours of work, so the interrupt surely lands in it.
  const std::string input = longTumFolder(dir, 20000);
  const Interrupted run = interruptedMapBuild(
      {input, "--octomap-exact", "--resolution", "0.01", "--threads", "1", "-q", "-o", out}, SIGINT, 1500);
  ASSERT_TRUE(run.exited);
  EXPECT_EQ(run.code, 1);  // interrupted, not finished
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(dir.path())) {
    if (e.path().filename() != "rgbd_dataset_freiburg1_long") ADD_FAILURE() << "left behind: " << e.path();
  }
}

TEST(MapBuild, MrptRawlogToBtAndPcd) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/tests_rgbd.rawlog");
  TempDir dir;
  const auto r = mapBuild({path.string(), "-o", dir.str("r.bt"), "-o", dir.str("r.pcd")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 frames used of 1 read"));
  octomap::OcTree bt(0.05);
  ASSERT_TRUE(bt.readBinary(dir.str("r.bt")));
  EXPECT_GT(bt.getNumLeafNodes(), 1000u);
  EXPECT_GT(loadPcd(dir.str("r.pcd")).size(), 1000u);
}

// --info on every shared MRPT file: the right count, or the clear stop message; never a crash.
TEST(MapBuild, InfoOnEveryMrptFile) {
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"tests_rgbd.rawlog", "\"CObservation3DRangeScan\": 1"},
      {"tests_rgbd_mrpt1.rawlog", "\"CObservation3DRangeScan\": 1"},
      {"test-3d-obs-ground.rawlog", "\"CObservation3DRangeScan\": 1"},
      {"localization_demo.rawlog", "\"CObservation2DRangeScan\": 37"},
      {"test-imu-obs-format3.rawlog", "\"CObservationIMU\": 1"},
      {"kf-slam_demo.rawlog", "\"CObservationBearingRange\": "}};
  std::size_t checked = 0;
  for (const auto& [file, text] : expected) {
    const auto path = test::sharedData("mrpt/" + file);
    if (path.empty()) {
      std::printf("note: mrpt/%s is neither shipped nor in the shared data; not checked\n", file.c_str());
      continue;
    }
    ++checked;
    const auto info = mapBuildStdout({"--info", "--json", path.string()});
    EXPECT_EQ(info.code, 0) << file;
    EXPECT_THAT(info.err, HasSubstr(text)) << file;
  }
  EXPECT_GE(checked, 5u) << "the five shipped MRPT rawlogs are always there";
}

TEST(MapBuild, TruncatedRawlogExitsOneNamingTheOffset) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/tests_rgbd.rawlog");
  TempDir dir;
  const std::string bytes = readAll(path.string());
  std::ofstream(dir.str("cut.rawlog"), std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
  std::ofstream(dir.str("m.bt")) << "previous";
  const auto r = mapBuild({dir.str("cut.rawlog"), "-o", dir.str("m.bt")});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("cut.rawlog"));
  EXPECT_THAT(r.err, HasSubstr("byte"));
  EXPECT_EQ(readAll(dir.str("m.bt")), "previous");
}

namespace {

/// A graph of turned scans of a room-sized cloud, written by OctoMap's own ScanGraph.
void writeOctomapGraph(const std::string& path) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> coord(-6.0f, 6.0f);
  std::uniform_real_distribution<double> angle(-3.1, 3.1);
  octomap::ScanGraph graph;
  for (int n = 0; n < 3; ++n) {
    auto* cloud = new octomap::Pointcloud();
    for (int i = 0; i < 1500; ++i) cloud->push_back(coord(rng), coord(rng), coord(rng) / 3);
    graph.addNode(cloud, octomap::pose6d(coord(rng) / 2, coord(rng) / 2, 0.3f, angle(rng) / 10, angle(rng) / 10, angle(rng)));
    graph.connectPrevious();
  }
  ASSERT_TRUE(graph.writeBinary(path));
}

/// graph2tree's options beyond -res and -m.
struct Graph2treeFlags {
  bool global = false;       ///< -g
  bool discretize = false;   ///< -discretize
  bool compress_ml = false;  ///< -compressML
  bool simple = false;       ///< -simple
};

/// graph2tree's tree, with OctoMap alone and graph2tree's own steps: each node's cloud
/// transformed by its pose, inserted from the transformed origin (-g: neither moves); with
/// -simple by insertPointCloudRays, with -compressML each scan followed by toMaxLikelihood and prune.
std::unique_ptr<octomap::OcTree> graph2treeTree(octomap::ScanGraph& graph, double res, double max_range, Graph2treeFlags flags = {}) {
  auto tree = std::make_unique<octomap::OcTree>(res);
  for (octomap::ScanNode* node : graph) {
    octomap::point3d origin = node->pose.trans();
    if (!flags.global) {
      const octomap::pose6d frame = node->pose;
      const octomap::point3d sensor = frame.inv().transform(frame.trans());
      node->scan->transform(frame);
      origin = frame.transform(sensor);
    }
    if (flags.simple) {
      tree->insertPointCloudRays(*node->scan, origin, max_range, false);
    } else {
      tree->insertPointCloud(*node->scan, origin, max_range, false, flags.discretize);
    }
    if (flags.compress_ml) {
      tree->toMaxLikelihood();
      tree->prune();
    }
  }
  return tree;
}
std::unique_ptr<octomap::OcTree> graph2treeTree(const std::string& graph_file, double res, double max_range, Graph2treeFlags flags = {}) {
  octomap::ScanGraph graph;
  EXPECT_TRUE(graph.readBinary(graph_file));
  return graph2treeTree(graph, res, max_range, flags);
}

/// A plain-text scan log (log2graph's input) of turned scans of a room-sized cloud.
std::string octomapScanLog() {
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> coord(-6.0f, 6.0f);
  std::uniform_real_distribution<float> angle(-3.1f, 3.1f);
  std::ostringstream log;
  log.precision(9);
  log << "# three scans\n";
  for (int n = 0; n < 3; ++n) {
    log << "NODE " << coord(rng) / 2 << ' ' << coord(rng) / 2 << " 0.3 " << angle(rng) / 10 << ' ' << angle(rng) / 10 << ' ' << angle(rng) << '\n';
    for (int i = 0; i < 1500; ++i) log << coord(rng) << ' ' << coord(rng) << ' ' << coord(rng) / 3 << '\n';
  }
  return log.str();
}

}  // namespace

// map-build on OctoMap's plain-text scan log builds what log2graph and then graph2tree build:
// the graph OctoMap's ScanGraph::readPlainASCII reads, inserted as graph2tree inserts it.
TEST(MapBuild, ScanLogsGiveLog2graphAndGraph2treesTree) {
  TempDir dir;
  const std::string log = octomapScanLog();
  std::ofstream(dir.str("scans.log"), std::ios::binary) << log;
  const std::vector<std::uint8_t> gz = gzipCompress(std::span(reinterpret_cast<const std::uint8_t*>(log.data()), log.size()));
  std::ofstream(dir.str("scans.txt.gz"), std::ios::binary).write(reinterpret_cast<const char*>(gz.data()), std::streamsize(gz.size()));
  octomap::ScanGraph graph;
  graph.readPlainASCII(dir.str("scans.log"));
  ASSERT_EQ(graph.size(), 3u);
  const std::unique_ptr<octomap::OcTree> reference = graph2treeTree(graph, 0.1, 4.0);
  EXPECT_GT(reference->getNumLeafNodes(), 1000u);
  std::ostringstream ot, bt;
  reference->write(ot);
  reference->writeBinary(bt);
  for (const std::vector<std::string>& input : std::vector<std::vector<std::string>>{
           {dir.str("scans.log")}, {dir.str("scans.txt.gz")}, {dir.str("scans.log"), "--format", "scanlog"}}) {
    std::vector<std::string> args = input;
    args.insert(args.end(), {"--octomap-exact", "--resolution", "0.1", "--max-range", "4", "-q", "-o", dir.str("m.bt"), "-o", dir.str("m.ot")});
    const auto r = mapBuild(args);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(readAll(dir.str("m.ot")) == ot.str()) << input[0];
    EXPECT_TRUE(readAll(dir.str("m.bt")) == bt.str()) << input[0];
  }
  // In tiles: the one-process map.
  const auto tiled = mapBuild({dir.str("scans.log"), "--octomap-exact", "--resolution", "0.1", "--max-range", "4", "-q", "-o", dir.str("t.bt"),
                               "--executor", "local", "--tile-depth", "9", "--groups", "2"});
  ASSERT_EQ(tiled.code, 0) << tiled.err;
  EXPECT_TRUE(readAll(dir.str("t.bt")) == bt.str());
  // --info counts the nodes and points; a malformed line stops the run naming file and line.
  const auto info = mapBuildStdout({"--info", "--json", dir.str("scans.log")});
  EXPECT_EQ(info.code, 0);
  EXPECT_THAT(info.err, HasSubstr("\"points\": 4500"));
  EXPECT_THAT(info.err, HasSubstr("\"nodes\": 3"));
  EXPECT_THAT(info.err, HasSubstr("OctoMap scan log"));
  std::ofstream(dir.str("bad.log"), std::ios::binary) << log.substr(0, 2000) << "\n1 2 x\n";
  const auto bad = mapBuild({dir.str("bad.log"), "-o", dir.str("bad.bt")});
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("bad.log"));
  EXPECT_THAT(bad.err, HasSubstr("not a number: 'x'"));
  EXPECT_FALSE(fs::exists(dir.str("bad.bt")));
}

// map-build on an OctoMap scan graph builds graph2tree's tree: its .ot is graph2tree's lossless
// map.bt.ot and its .bt graph2tree's maximum-likelihood map.bt, byte for byte.
TEST(MapBuild, ScanGraphsGiveGraph2treesTree) {
  TempDir dir;
  writeOctomapGraph(dir.str("room.graph"));
  struct Case {
    std::string graph;
    double res, max_range;
    bool global;
  };
  const std::vector<Case> cases = {{dir.str("room.graph"), 0.1, -1, false},
                                   {dir.str("room.graph"), 0.05, 4.0, false},
                                   {dir.str("room.graph"), 0.1, -1, true},
                                   {test::projectData("octomap/spherical_scan.graph").string(), 0.05, -1, false}};
  for (const Case& c : cases) {
    const std::string what = c.graph + " at " + std::to_string(c.res) + " m, max range " + std::to_string(c.max_range) + (c.global ? ", -g" : "");
    std::vector<std::string> args = {c.graph, "--octomap-exact", "--resolution", std::to_string(c.res), "--max-range",
                                     std::to_string(c.max_range), "-q", "-o", dir.str("m.bt"), "-o", dir.str("m.ot")};
    if (c.global) args.push_back("--graph-global");
    const auto r = mapBuild(args);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::unique_ptr<octomap::OcTree> reference = graph2treeTree(c.graph, c.res, c.max_range, {.global = c.global});
    EXPECT_GT(reference->getNumLeafNodes(), 1000u) << what;
    std::ostringstream ot, bt;
    reference->write(ot);           // graph2tree's map.bt.ot
    reference->writeBinary(bt);     // graph2tree's map.bt (this makes the tree maximum-likelihood)
    EXPECT_TRUE(readAll(dir.str("m.ot")) == ot.str()) << what;
    EXPECT_TRUE(readAll(dir.str("m.bt")) == bt.str()) << what;
  }
  // graph2tree -discretize: OctoMap's insertPointCloud(discretize = true), leaf for leaf.
  {
    octomap::ScanGraph graph;
    ASSERT_TRUE(graph.readBinary(dir.str("room.graph")));
    std::ostringstream ot;
    graph2treeTree(graph, 0.1, -1, {.discretize = true})->write(ot);
    const auto d = mapBuild({dir.str("room.graph"), "--octomap-exact", "--octomap-discretize", "--resolution", "0.1", "-q", "-o", dir.str("d.ot")});
    ASSERT_EQ(d.code, 0) << d.err;
    EXPECT_TRUE(readAll(dir.str("d.ot")) == ot.str()) << "--octomap-discretize";
    EXPECT_EQ(mapBuild({dir.str("room.graph"), "--octomap-exact", "--discretize", "true", "-o", dir.str("x.ot")}).code, 2)
        << "--discretize is the voxel map's: never silently ignored";
    EXPECT_EQ(mapBuild({dir.str("room.graph"), "--octomap-discretize", "-o", dir.str("x.ot")}).code, 2);
  }
  // graph2tree -compressML: maximum likelihood and pruning after every scan, the lossless .ot
  // and the .bt both of that tree.
  {
    const std::unique_ptr<octomap::OcTree> compressed = graph2treeTree(dir.str("room.graph"), 0.1, 4.0, {.compress_ml = true});
    std::ostringstream ot, bt;
    compressed->write(ot);
    compressed->writeBinary(bt);
    const auto m = mapBuild({dir.str("room.graph"), "--octomap-exact", "--octomap-compress-ml", "--resolution", "0.1", "--max-range", "4", "-q",
                             "-o", dir.str("ml.ot"), "-o", dir.str("ml.bt")});
    ASSERT_EQ(m.code, 0) << m.err;
    EXPECT_TRUE(readAll(dir.str("ml.ot")) == ot.str()) << "--octomap-compress-ml .ot";
    EXPECT_TRUE(readAll(dir.str("ml.bt")) == bt.str()) << "--octomap-compress-ml .bt";
    std::ostringstream uncompressed;
    graph2treeTree(dir.str("room.graph"), 0.1, 4.0)->write(uncompressed);
    EXPECT_FALSE(readAll(dir.str("ml.ot")) == uncompressed.str()) << "the compression changes the lossless tree";
    // graph2tree -simple (with -compressML too): insertPointCloudRays, ray by ray.
    for (const bool ml : {false, true}) {
      const std::unique_ptr<octomap::OcTree> simple = graph2treeTree(dir.str("room.graph"), 0.1, -1, {.compress_ml = ml, .simple = true});
      std::ostringstream sot;
      simple->write(sot);
      std::vector<std::string> args = {dir.str("room.graph"), "--octomap-exact", "--octomap-simple", "--resolution", "0.1", "-q", "-o", dir.str("s.ot")};
      if (ml) args.push_back("--octomap-compress-ml");
      const auto s = mapBuild(args);
      ASSERT_EQ(s.code, 0) << s.err;
      EXPECT_TRUE(readAll(dir.str("s.ot")) == sot.str()) << "--octomap-simple" << (ml ? " --octomap-compress-ml" : "");
    }
    for (const std::vector<std::string>& refused : std::vector<std::vector<std::string>>{
             {"--octomap-compress-ml", "-o", dir.str("x.bt")},
             {"--octomap-exact", "--octomap-compress-ml", "--colour", "-o", dir.str("x.ot")},
             {"--octomap-exact", "--octomap-compress-ml", "-o", dir.str("x.pcd")},
             {"--octomap-exact", "--octomap-compress-ml", "-o", dir.str("x.bt"), "--executor", "local"},
             {"--octomap-simple", "-o", dir.str("x.bt")},
             {"--octomap-exact", "--octomap-simple", "--max-range", "4", "-o", dir.str("x.bt")},
             {"--octomap-exact", "--octomap-simple", "--octomap-discretize", "-o", dir.str("x.bt")},
             {"--octomap-exact", "--octomap-simple", "-o", dir.str("x.bt"), "--executor", "local"}}) {
      std::vector<std::string> args = {dir.str("room.graph")};
      args.insert(args.end(), refused.begin(), refused.end());
      const auto r = mapBuild(args);
      EXPECT_EQ(r.code, 2) << refused[refused.size() - 1] << ": " << r.err;
      EXPECT_THAT(r.err, testing::AnyOf(HasSubstr("compress"), HasSubstr("simple"))) << r.err;
      EXPECT_FALSE(fs::exists(dir.str("x.bt")) || fs::exists(dir.str("x.ot")) || fs::exists(dir.str("x.pcd")));
    }
  }
  // The default voxel map takes the same points: a map OctoMap reads, occupied where they are.
  const auto r = mapBuild({dir.str("room.graph"), "--resolution", "0.1", "-q", "-o", dir.str("v.bt")});
  ASSERT_EQ(r.code, 0) << r.err;
  octomap::OcTree voxels(0.1);
  ASSERT_TRUE(voxels.readBinary(dir.str("v.bt")));
  EXPECT_GT(voxels.getNumLeafNodes(), 1000u);
}

TEST(MapBuild, ScanGraphInfoAndErrors) {
  TempDir dir;
  const std::string sample = test::projectData("octomap/spherical_scan.graph").string();
  const auto info = mapBuildStdout({"--info", "--json", sample});
  EXPECT_EQ(info.code, 0);
  EXPECT_THAT(info.err, HasSubstr("\"points\": 10201"));
  EXPECT_THAT(info.err, HasSubstr("OctoMap scan graph"));
  // The nodes carry their poses: a trajectory is a usage error.
  const auto poses = mapBuild({sample, "--poses", shippedTum() + "/groundtruth.txt", "-o", dir.str("m.bt")});
  EXPECT_EQ(poses.code, 2);
  EXPECT_THAT(poses.err, HasSubstr("--poses does not apply"));
  // A cut file: exit 1 naming the file, and no output.
  const std::string bytes = readAll(sample);
  std::ofstream(dir.str("cut.graph"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const auto cut = mapBuild({dir.str("cut.graph"), "-o", dir.str("cut.bt")});
  EXPECT_EQ(cut.code, 1);
  EXPECT_THAT(cut.err, HasSubstr("cut.graph"));
  EXPECT_THAT(cut.err, HasSubstr("truncated"));
  EXPECT_FALSE(fs::exists(dir.str("cut.bt")));
}

// Tiled builds re-read the graph's nodes by index: the merged map is the one-process map.
TEST(MapBuild, ScanGraphInTilesIsTheOneProcessMap) {
  TempDir dir;
  writeOctomapGraph(dir.str("room.graph"));
  for (const std::vector<std::string>& mode : std::vector<std::vector<std::string>>{{"--discretize=true"}, {"--octomap-exact"},
                                                                                    {"--octomap-exact", "--octomap-discretize"}}) {
    std::vector<std::string> args = {dir.str("room.graph"), "--resolution", "0.1", "-q"};
    args.insert(args.end(), mode.begin(), mode.end());
    std::vector<std::string> one_args = args, tiled_args = args;
    one_args.insert(one_args.end(), {"-o", dir.str("one.bt")});
    tiled_args.insert(tiled_args.end(), {"-o", dir.str("tiled.bt"), "--executor", "local", "--tile-depth", "9", "--groups", "2"});
    const auto one = mapBuild(one_args);
    ASSERT_EQ(one.code, 0) << one.err;
    const auto tiled = mapBuild(tiled_args);
    ASSERT_EQ(tiled.code, 0) << tiled.err;
    EXPECT_TRUE(readAll(dir.str("one.bt")) == readAll(dir.str("tiled.bt"))) << mode.back();
  }
}
