// Tiled map-build (plan, tile, merge; --executor local) gives byte for byte the one-process map.
#include "MapBuildRunner.h"

#include <rangemap/maps/io/OctreeFiles.h>
#include <rangemap/maps/io/OctreeMapSet.h>

#include <nlohmann/json.hpp>

#include <gmock/gmock.h>

#include <cstdlib>
#include <filesystem>
#include <algorithm>
#include <array>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace rangemap::test {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

void expectSameFile(const std::string& a, const std::string& b, const std::string& what) {
  const std::string x = readAll(a), y = readAll(b);
  ASSERT_FALSE(x.empty()) << a;
  EXPECT_TRUE(x == y) << what << ": " << a << " (" << x.size() << " bytes) differs from " << b << " (" << y.size() << " bytes)";
}

/// The fragment files of a plan folder with their contents.
std::map<std::string, std::string> fragmentsIn(const std::string& plan_dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(fs::path(plan_dir) / "fragments")) out[e.path().filename().string()] = readAll(e.path().string());
  return out;
}

nlohmann::json planOf(const std::string& plan_dir) {
  std::ifstream in(fs::path(plan_dir) / "plan.json");
  return nlohmann::json::parse(in);
}

TEST(MapBuildTiles, LocalExecutorGivesTheOneProcessMapOnTheShippedTumFrames) {
  const TempDir dir;
  ASSERT_EQ(mapBuild({shippedTum(), "-o", dir.str("one.bt"), "-o", dir.str("one.ot"), "-q"}).code, 0);
  for (const std::string depth : {"0", "10", "13"}) {
    for (const std::string groups : {"1", "3"}) {
      const auto r = mapBuild({shippedTum(), "-o", dir.str("t.bt"), "-o", dir.str("t.ot"), "-q", "--executor", "local", "--tile-depth", depth,
                               "--groups", groups, "--workers", "2"});
      ASSERT_EQ(r.code, 0) << r.err;
      expectSameFile(dir.str("t.bt"), dir.str("one.bt"), "depth " + depth + ", " + groups + " groups");
      expectSameFile(dir.str("t.ot"), dir.str("one.ot"), "depth " + depth + ", " + groups + " groups");
      EXPECT_FALSE(fs::exists(dir.str("t.bt.tiles"))) << "the plan folder outlived a successful build";
    }
  }
}

TEST(MapBuildTiles, HotTilesAreSplitIntoTheirChildren) {
  // At depth 10 (51 cm tiles at 5 cm) some tiles of the room hold far more than a fifth of the
  // work: the plan splits them, so tiles of several depths are merged.
  const TempDir dir;
  ASSERT_EQ(mapBuild({shippedTum(), "-o", dir.str("one.bt"), "-o", dir.str("one.ot"), "-q"}).code, 0);
  const auto r = mapBuild({shippedTum(), "-o", dir.str("t.bt"), "-o", dir.str("t.ot"), "-q", "--executor", "local", "--tile-depth", "10",
                           "--groups", "5", "--keep-plan"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::set<int> depths;
  const nlohmann::json plan = planOf(dir.str("t.bt.tiles"));
  for (const auto& t : plan["tiles"]) depths.insert(t["depth"].get<int>());
  EXPECT_GT(depths.size(), 1u);
  EXPECT_GT(*depths.rbegin(), 10);
  expectSameFile(dir.str("t.bt"), dir.str("one.bt"), "split tiles .bt");
  expectSameFile(dir.str("t.ot"), dir.str("one.ot"), "split tiles .ot");
}

TEST(MapBuildTiles, LocalExecutorGivesTheOctomapExactMap) {
  const TempDir dir;
  ASSERT_EQ(mapBuild({shippedTum(), "--octomap-exact", "-o", dir.str("one.bt"), "-o", dir.str("one.ot"), "-q"}).code, 0);
  const auto r = mapBuild({shippedTum(), "--octomap-exact", "-o", dir.str("t.bt"), "-o", dir.str("t.ot"), "-q", "--executor", "local",
                           "--tile-depth", "11", "--groups", "4", "--workers", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  expectSameFile(dir.str("t.bt"), dir.str("one.bt"), "--octomap-exact .bt");
  expectSameFile(dir.str("t.ot"), dir.str("one.ot"), "--octomap-exact .ot");
}

TEST(MapBuildTiles, StepsRunByHandAreIdempotentAndAMissingGroupIsNamed) {
  const TempDir dir;
  const std::string plan = dir.str("plan");
  ASSERT_EQ(mapBuild({shippedTum(), "-o", dir.str("one.ot"), "-q"}).code, 0);
  auto r = mapBuild({"plan", shippedTum(), "-o", dir.str("t.ot"), "--tile-depth", "12", "--groups", "3", plan});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("in 3 groups"));
  ASSERT_EQ(mapBuild({"tile", plan, "--group", "2"}).code, 0);
  ASSERT_EQ(mapBuild({"tile", plan, "--group", "0"}).code, 0);
  r = mapBuild({"merge", plan});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("tile group 1 has not been built"));
  EXPECT_FALSE(fs::exists(dir.str("t.ot")));
  ASSERT_EQ(::setenv("SLURM_ARRAY_TASK_ID", "1", 1), 0);  // as a Slurm array task finds its group
  r = mapBuild({"tile", plan});
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(mapBuild({"merge", plan}).code, 0);
  expectSameFile(dir.str("t.ot"), dir.str("one.ot"), "steps by hand");
  // A task run again writes nothing new; one killed (its fragment lost) and run again writes the
  // same bytes.
  const auto built = fragmentsIn(plan);
  r = mapBuild({"tile", plan, "--group", "1"});
  EXPECT_THAT(r.err, HasSubstr("every tile is built"));
  const auto first = built.begin()->first;
  fs::remove(fs::path(plan) / "fragments" / first);
  const int group = [&] {
    for (int g = 0; g < 3; ++g) {
      mapBuild({"tile", plan, "--group", std::to_string(g)});
      if (fs::exists(fs::path(plan) / "fragments" / first)) return g;
    }
    return -1;
  }();
  EXPECT_GE(group, 0);
  EXPECT_EQ(fragmentsIn(plan), built);
  ASSERT_EQ(mapBuild({"merge", plan}).code, 0);
  expectSameFile(dir.str("t.ot"), dir.str("one.ot"), "after a re-run task");
}

/// A TUM folder of four frames, the shipped first depth image seen from 8 m apart along x (so
/// that each frame reaches tiles of its own), and its trajectory with the last frame moved by
/// `dx` metres.
std::string spreadTumFolder(const TempDir& dir, const std::string& name, double dx) {
  const fs::path folder = dir.path() / name;
  fs::create_directories(folder / "depth");
  std::ifstream list(fs::path(shippedTum()) / "depth.txt");
  std::string first;
  for (std::string line; std::getline(list, line);) {
    if (!line.empty() && line[0] != '#') {
      first = line.substr(line.find(' ') + 1);
      break;
    }
  }
  fs::copy_file(fs::path(shippedTum()) / first, folder / "depth" / "frame.png");
  std::ofstream depth(folder / "depth.txt"), truth(folder / "groundtruth.txt");
  for (int i = 0; i < 4; ++i) {
    const double t = 1000.0 + i;
    depth << std::fixed << t << " depth/frame.png\n";
    truth << std::fixed << t - 0.01 << " " << 8.0 * i + (i == 3 ? dx : 0.0) << " 0.6 1.5 0.66 0.65 -0.29 -0.23\n";
    truth << std::fixed << t + 0.01 << " " << 8.0 * i + (i == 3 ? dx : 0.0) << " 0.6 1.5 0.66 0.65 -0.29 -0.23\n";
  }
  return folder.string();
}

TEST(MapBuildTiles, ReplanningAfterAPoseCorrectionRebuildsOnlyTheTilesItsFramesReach) {
  const TempDir dir;
  const std::string plan = dir.str("plan"), input = spreadTumFolder(dir, "rgbd_dataset_freiburg1_run", 0.0);
  const std::string truth = input + "/groundtruth.txt";
  const std::string moved = spreadTumFolder(dir, "rgbd_dataset_freiburg1_moved", 0.04) + "/groundtruth.txt";
  const std::vector<std::string> tiled = {"-o", dir.str("t.bt"), "-q", "--executor", "local", "--tile-depth", "12", "--groups", "3",
                                          "--plan-dir", plan, "--keep-plan"};
  auto args = tiled;
  args.insert(args.begin(), {input, "--poses", truth});
  ASSERT_EQ(mapBuild(args).code, 0);
  const nlohmann::json before = planOf(plan);
  const auto built = fragmentsIn(plan);
  args = tiled;
  args.insert(args.begin(), {input, "--poses", moved});
  const auto r = mapBuild(args);
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(mapBuild({input, "--poses", moved, "-o", dir.str("one.bt"), "-q"}).code, 0);
  expectSameFile(dir.str("t.bt"), dir.str("one.bt"), "after the pose correction");
  // The tiles the moved frame reaches, under its old or its new pose, were built again; every
  // other fragment is the one built before.
  const nlohmann::json after = planOf(plan);
  ASSERT_EQ(after["frames"].size(), 4u);
  std::set<std::string> reached;
  auto name = [](const nlohmann::json& t) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "out0-d%d-%012llx.frag", t["depth"].get<int>(), t["code"].get<unsigned long long>());
    return std::string(buf);
  };
  for (const nlohmann::json* p : {&before, &after}) {
    for (std::size_t f = 0; f < 4; ++f) {
      if (before["frames"][f]["pose"] == after["frames"][f]["pose"]) continue;
      EXPECT_EQ(f, 3u);
      for (const auto& t : (*p)["frames"][f]["tiles"]) reached.insert(name((*p)["tiles"][t.get<std::size_t>()]));
    }
  }
  ASSERT_FALSE(reached.empty());
  const auto now = fragmentsIn(plan);
  std::size_t kept = 0;
  for (const auto& [file, bytes] : now) {
    if (reached.contains(file)) continue;
    ASSERT_TRUE(built.contains(file)) << file << ": a tile the moved frame does not reach is new";
    EXPECT_EQ(bytes, built.at(file)) << file;
    ++kept;
  }
  EXPECT_GT(kept, 2 * reached.size()) << "three of the four frames did not move";
  EXPECT_THAT(r.err, ::testing::Not(HasSubstr("error")));
}

TEST(MapBuildTiles, SharedTumSixtyFramesTiledEqualTheOneProcessMap) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "tum_rgbd_fr1_rpy");
  const TempDir dir;
  for (const bool exact : {false, true}) {
    std::vector<std::string> one = {path.string(), "-q", "-o", dir.str("one.bt"), "-o", dir.str("one.ot")};
    std::vector<std::string> tiled = {path.string(), "-q", "-o", dir.str("t.bt"), "-o", dir.str("t.ot"), "--executor", "local",
                                      "--tile-depth", exact ? "12" : "10", "--groups", exact ? "3" : "4"};
    if (exact) one.push_back("--octomap-exact"), tiled.push_back("--octomap-exact");
    ASSERT_EQ(mapBuild(one).code, 0);
    const auto r = mapBuild(tiled);
    ASSERT_EQ(r.code, 0) << r.err;
    expectSameFile(dir.str("t.bt"), dir.str("one.bt"), exact ? "60 TUM frames, --octomap-exact .bt" : "60 TUM frames .bt");
    expectSameFile(dir.str("t.ot"), dir.str("one.ot"), exact ? "60 TUM frames, --octomap-exact .ot" : "60 TUM frames .ot");
  }
}

TEST(MapBuildTiles, SharedKittiScansTiledEqualTheOneProcessMap) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "kitti_odometry_00_excerpt/sequences/00");
  const TempDir dir;
  const std::vector<std::string> common = {path.string(), "--resolution", "0.1", "--max-range", "30", "-q"};
  for (const bool exact : {false, true}) {
    auto one = common, tiled = common;
    for (auto* a : {&one, &tiled}) {
      if (exact) a->push_back("--octomap-exact");
    }
    one.insert(one.end(), {"-o", dir.str("one.bt"), "-o", dir.str("one.ot")});
    tiled.insert(tiled.end(), {"-o", dir.str("t.bt"), "-o", dir.str("t.ot"), "--executor", "local", "--tile-depth", exact ? "11" : "9",
                               "--groups", "3", "--workers", "2"});
    ASSERT_EQ(mapBuild(one).code, 0);
    const auto r = mapBuild(tiled);
    ASSERT_EQ(r.code, 0) << r.err;
    expectSameFile(dir.str("t.bt"), dir.str("one.bt"), exact ? "KITTI --octomap-exact .bt" : "KITTI .bt");
    expectSameFile(dir.str("t.ot"), dir.str("one.ot"), exact ? "KITTI --octomap-exact .ot" : "KITTI .ot");
  }
}

TEST(MapBuildTiles, MapSetOutputAgreesWithTheBtAndReplacesAnOldSet) {
  const TempDir dir;
  for (int run = 0; run < 2; ++run) {  // the second run writes over the first's set
    const auto r = mapBuild({shippedTum(), "-o", dir.str("m.mapset"), "-o", dir.str("m.bt"), "-q", "--count", run == 0 ? "3" : "10"});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const io::OctreeMapSet set = io::OctreeMapSet::open(dir.str("m.mapset"));
  const OccupancyOctree bt = io::readBt(dir.str("m.bt"));
  std::size_t known = 0;
  for (double x = -3; x < 3; x += 0.037) {
    for (double y = -3; y < 3; y += 0.041) {
      for (double z = -1; z < 3; z += 0.13) {
        const Eigen::Vector3d p(x, y, z);
        ASSERT_EQ(set.stateAt(p), bt.stateAt(p)) << p.transpose();
        known += bt.stateAt(p) != Occupancy::unknown;
      }
    }
  }
  EXPECT_GT(known, 5000u);
  std::size_t beside = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) beside += e.path().filename().string().starts_with("m.mapset") ? 1 : 0;
  EXPECT_EQ(beside, 1u);
}

std::vector<std::array<double, 3>> sortedPoints(const std::string& pcd) {
  std::vector<std::array<double, 3>> out;
  for (const Eigen::Vector3d& p : loadPcd(pcd)) out.push_back({p.x(), p.y(), p.z()});
  std::sort(out.begin(), out.end());
  return out;
}

TEST(MapBuildTiles, CloudsAndPreviewsFromTilesHoldTheOneProcessPoints) {
  const TempDir dir;
  for (const bool exact : {false, true}) {
    std::vector<std::string> one = {shippedTum(), "-q", "-o", dir.str("one.pcd"), "-o", dir.str("one.png"), "-o", dir.str("one.bt")};
    std::vector<std::string> tiled = {shippedTum(), "-q", "-o", dir.str("t.pcd"), "-o", dir.str("t.png"), "-o", dir.str("t.bt"),
                                      "--executor", "local", "--tile-depth", "11", "--groups", "3"};
    if (exact) one.push_back("--octomap-exact"), tiled.push_back("--octomap-exact");  // the .bt from the octree, the cloud from the voxel map
    ASSERT_EQ(mapBuild(one).code, 0);
    const auto r = mapBuild(tiled);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto a = sortedPoints(dir.str("one.pcd")), b = sortedPoints(dir.str("t.pcd"));
    EXPECT_GT(a.size(), 1000u);
    EXPECT_TRUE(a == b) << a.size() << " points in one process, " << b.size() << " from tiles";
    expectSameFile(dir.str("t.png"), dir.str("one.png"), "the top view");
    expectSameFile(dir.str("t.bt"), dir.str("one.bt"), exact ? "--octomap-exact .bt beside a cloud" : ".bt beside a cloud");
  }
}

TEST(MapBuildTiles, UsageAndRuntimeErrors) {
  const TempDir dir;
  auto r = mapBuild({shippedTum(), "-o", dir.str("m.html"), "--executor", "local"});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("is none of them"));
  r = mapBuild({shippedTum(), "-o", dir.str("m.pcd"), "--map", "points", "--executor", "local"});
  EXPECT_EQ(r.code, 2);
  r = mapBuild({"plan", shippedTum(), "-o", dir.str("m.ot"), "--colour", dir.str("plan")});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("colour"));
  r = mapBuild({shippedTum(), "-o", dir.str("m.bt"), "--executor", "local", "--tile-depth", "14"});
  EXPECT_EQ(r.code, 2);
  r = mapBuild({"merge", dir.str("nowhere")});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("plan.json"));
  ASSERT_EQ(mapBuild({"plan", shippedTum(), "-o", dir.str("m.bt"), "--groups", "2", dir.str("plan")}).code, 0);
  r = mapBuild({"tile", dir.str("plan"), "--group", "2"});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("group 2 is not in 0..1"));
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  EXPECT_EQ(mapBuild({"tile", dir.str("plan")}).code, 2);
  // An input changed after planning: the frame the plan names is not there.
  const fs::path copy = dir.path() / "rgbd_dataset_freiburg1_copy";
  fs::copy(shippedTum(), copy, fs::copy_options::recursive);
  ASSERT_EQ(mapBuild({"plan", copy.string(), "-o", dir.str("c.bt"), "--groups", "1", dir.str("cplan")}).code, 0);
  {
    std::ifstream in(copy / "depth.txt");
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    in.close();
    std::ofstream out(copy / "depth.txt", std::ios::trunc);
    for (std::size_t i = 0; i + 1 < lines.size(); ++i) out << lines[i] << "\n";  // the last frame gone
  }
  r = mapBuild({"tile", dir.str("cplan"), "--group", "0"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("of the tile plan is not in the input"));
  // A damaged plan: an error naming it.
  std::ofstream(dir.str("plan/plan.json"), std::ios::trunc) << "{\"format\": \"rangemap tile plan\", \"version\": 1}";
  r = mapBuild({"tile", dir.str("plan"), "--group", "0"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("plan.json"));
}

}  // namespace
}  // namespace rangemap::test
