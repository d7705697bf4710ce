// map-build's options end to end: a rawlog with a pose file, --config and --set, --bbox,
// --every/--first/--count, --colour, SIGTERM and the progress output.
#include "MapBuildRunner.h"

#include <TestData.h>
#include <rangemap/observation/io/RawlogWriter.h>
#include <rangemap/observation/io/TumRgbdFolder.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <pcl/io/ply_io.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <tuple>

using namespace rangemap;
using namespace rangemap::test;
using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

namespace {

using Leaves = std::set<std::tuple<int, int, int, int>>;

/// The occupied leaves of a .bt: key and depth.
Leaves occupiedLeaves(const std::string& path) {
  octomap::OcTree tree(0.1);
  EXPECT_TRUE(tree.readBinary(path)) << path;
  Leaves out;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::OcTreeKey k = it.getKey();
    out.emplace(k[0], k[1], k[2], int(it.getDepth()));
  }
  return out;
}

/// The shipped TUM frames written as an observations-only rawlog (timestamps, sensor pose, no
/// robot pose): the input of a rawlog + pose-file run.
std::string shippedTumAsRawlog(const TempDir& dir) {
  const io::TumRgbdFolder folder(shippedTum());
  const std::string path = dir.str("tum.rawlog");
  io::RawlogWriter writer(path, "the shipped TUM frames");
  for (std::size_t f = 0; f < folder.size(); ++f) writer.write(*folder.load(f));
  writer.close();
  return path;
}

}  // namespace

// A rawlog with --poses: each observation takes the trajectory's pose at its own timestamp, so
// the map is the one map-build makes of the TUM folder with its groundtruth.txt.
TEST(MapBuildOptions, RawlogWithAPoseFileMatchesTheFolderRun) {
  TempDir dir;
  const std::string rawlog = shippedTumAsRawlog(dir);
  const std::string poses = shippedTum() + "/groundtruth.txt";
  const auto a = mapBuild({rawlog, "--poses", poses, "-o", dir.str("rawlog.bt")});
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_THAT(a.err, HasSubstr("10 frames used of 10 read"));
  const auto b = mapBuild({shippedTum(), "-o", dir.str("folder.bt")});
  ASSERT_EQ(b.code, 0) << b.err;
  const Leaves from_rawlog = occupiedLeaves(dir.str("rawlog.bt")), from_folder = occupiedLeaves(dir.str("folder.bt"));
  ASSERT_GT(from_folder.size(), 1000u);
  // The rawlog stores depths as integers of rangeUnits and reads them back through that unit: the
  // same values, but possibly not the same float rounding, which may move a point across a voxel
  // border now and then.
  std::size_t common = 0;
  for (const auto& leaf : from_rawlog) common += from_folder.count(leaf);
  EXPECT_GE(double(common), 0.999 * double(from_folder.size()));
  EXPECT_GE(double(common), 0.999 * double(from_rawlog.size()));

  // Without poses the robot sits at the origin: a different map.
  const auto c = mapBuild({rawlog, "-o", dir.str("no_poses.bt")});
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(readAll(dir.str("no_poses.bt")), readAll(dir.str("rawlog.bt")));
}

// --config (a JSON file of long option names) and --set key=value give the map the flags give.
TEST(MapBuildOptions, ConfigFileAndSetEqualTheFlags) {
  TempDir dir;
  const auto flags = mapBuild({shippedTum(), "--resolution", "0.1", "--max-range", "2.5", "--count", "5", "-o", dir.str("flags.bt")});
  ASSERT_EQ(flags.code, 0) << flags.err;
  std::ofstream(dir.str("build.json")) << R"({"resolution": 0.1, "max-range": 2.5, "count": 5})";
  const auto config = mapBuild({shippedTum(), "--config", dir.str("build.json"), "-o", dir.str("config.bt")});
  ASSERT_EQ(config.code, 0) << config.err;
  EXPECT_EQ(readAll(dir.str("config.bt")), readAll(dir.str("flags.bt")));
  const auto set = mapBuild({shippedTum(), "--set", "resolution=0.1", "--set", "max-range=2.5", "--set", "count=5", "-o",
                             dir.str("set.bt")});
  ASSERT_EQ(set.code, 0) << set.err;
  EXPECT_EQ(readAll(dir.str("set.bt")), readAll(dir.str("flags.bt")));
  // A flag after the file overrides it.
  const auto both = mapBuild({shippedTum(), "--config", dir.str("build.json"), "--resolution", "0.05", "-o", dir.str("both.bt")});
  ASSERT_EQ(both.code, 0) << both.err;
  EXPECT_NE(readAll(dir.str("both.bt")), readAll(dir.str("flags.bt")));
  std::ofstream(dir.str("bad.json")) << R"({"resolution": )";
  const auto bad = mapBuild({shippedTum(), "--config", dir.str("bad.json"), "-o", dir.str("bad.bt")});
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("bad.json"));
}

// --bbox keeps the end points inside the box (world frame) and counts the rest.
TEST(MapBuildOptions, BboxKeepsOnlyEndPointsInsideTheBox) {
  TempDir dir;
  const auto r = mapBuild({shippedTum(), "--bbox", "0", "-1", "0", "2", "1", "2", "-o", dir.str("box.pcd")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, ::testing::Not(HasSubstr(" 0 outside --bbox")));
  const auto points = loadPcd(dir.str("box.pcd"));
  ASSERT_GT(points.size(), 100u);
  for (const auto& p : points) {
    // Occupied voxels hold kept end points: their centres lie within half a voxel of the box.
    EXPECT_TRUE(p.x() > -0.03 && p.x() < 2.03 && p.y() > -1.03 && p.y() < 1.03 && p.z() > -0.03 && p.z() < 2.03) << p.transpose();
  }
}

// --first, --count and --every choose the frames.
TEST(MapBuildOptions, FrameSelection) {
  TempDir dir;
  const auto every = mapBuild({shippedTum(), "--every", "3", "-o", dir.str("every.bt")});
  ASSERT_EQ(every.code, 0) << every.err;
  EXPECT_THAT(every.err, HasSubstr("4 frames used of 10 read"));  // frames 0, 3, 6, 9
  const auto window = mapBuild({shippedTum(), "--first", "2", "--count", "3", "-o", dir.str("window.bt")});
  ASSERT_EQ(window.code, 0) << window.err;
  EXPECT_THAT(window.err, HasSubstr("3 frames used of"));
}

// An observation the sensor model cannot take (a rawlog's NaN stdError with --sensor-model range:
// stdError is metadata, which files may hold as anything) stops the run naming the frame, and
// nothing is written; the point-hit model does not read it.
TEST(MapBuildOptions, AFrameTheSensorModelCannotTakeIsNamed) {
  TempDir dir;
  const io::TumRgbdFolder folder(shippedTum());
  const std::string rawlog = dir.str("nan.rawlog");
  io::RawlogWriter writer(rawlog, "a NaN stdError in the third frame");
  for (std::size_t f = 0; f < 3; ++f) {
    auto obs = folder.load(f);
    if (f == 2) obs->stdError = std::nanf("");
    writer.write(*obs);
  }
  writer.close();
  const auto ranged = mapBuild({rawlog, "--sensor-model", "range", "-o", dir.str("m.bt")});
  EXPECT_EQ(ranged.code, 1) << ranged.err;
  EXPECT_THAT(ranged.err, HasSubstr(rawlog + ", frame 2: range sensor model: the observation's stdError is nan"));
  EXPECT_FALSE(std::filesystem::exists(dir.str("m.bt")));
  // Projective insertion takes the depth image whole, in the pipeline's last stage: named too.
  const auto projected = mapBuild({rawlog, "--sensor-model", "range", "--insertion", "projective", "-o", dir.str("m.bt")});
  EXPECT_EQ(projected.code, 1) << projected.err;
  EXPECT_THAT(projected.err, HasSubstr(rawlog + ", frame 2: range sensor model: the observation's stdError is nan"));
  EXPECT_FALSE(std::filesystem::exists(dir.str("m.bt")));
  const auto point = mapBuild({rawlog, "-o", dir.str("m.bt")});
  EXPECT_EQ(point.code, 0) << point.err;
}

// A run that can use no frame fails, writes nothing and says what became of the frames it read.
TEST(MapBuildOptions, ARunWithoutUsableFramesSaysWhy) {
  TempDir dir;
  const auto beyond = mapBuild({shippedTum(), "--first", "20", "-o", dir.str("m.bt")});
  EXPECT_EQ(beyond.code, 1) << beyond.err;
  EXPECT_THAT(beyond.err, HasSubstr("no frame could be used (10 read: 10 not selected by --first/--count/--every)"));
  // A trajectory that ends before the first depth frame (1305031229.53): no frame has a pose.
  std::ofstream(dir.str("early.txt")) << "1305031100.0 0 0 0 0 0 0 1\n1305031100.1 0 0 0 0 0 0 1\n";
  const auto early = mapBuild({shippedTum(), "--poses", dir.str("early.txt"), "-o", dir.str("m.bt")});
  EXPECT_EQ(early.code, 1) << early.err;
  EXPECT_THAT(early.err, HasSubstr("(10 read: 10 no pose: after the trajectory ends)"));
  // A rawlog of landmarks and odometry only: nothing is read, and the error lists what it holds.
  const auto landmarks = mapBuild({projectData("mrpt/kf-slam_demo.rawlog").string(), "-o", dir.str("m.bt")});
  EXPECT_EQ(landmarks.code, 1) << landmarks.err;
  EXPECT_THAT(landmarks.err, HasSubstr("no frame could be used (0 read); the input holds 250 CActionRobotMovement2D, "
                                       "250 CObservationBearingRange"));
  EXPECT_FALSE(std::filesystem::exists(dir.str("m.bt")));
}

// --colour: the .ply carries the RGB frames' colours.
TEST(MapBuildOptions, ColourReachesThePly) {
  TempDir dir;
  const auto r = mapBuild({shippedTum(), "--colour", "-o", dir.str("c.ply")});
  ASSERT_EQ(r.code, 0) << r.err;
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  pcl::PLYReader reader;
  ASSERT_EQ(reader.read(dir.str("c.ply"), cloud), 0);
  ASSERT_GT(cloud.size(), 1000u);
  std::set<std::tuple<int, int, int>> colours;
  for (const auto& p : cloud) colours.emplace(p.r, p.g, p.b);
  EXPECT_GT(colours.size(), 100u) << "the colours are not the images'";
}

// SIGTERM, like SIGINT, stops the run without leaving an output; without -q the run reports its
// progress on standard error meanwhile (a line every 5 s when standard error is not a terminal).
TEST(MapBuildOptions, SigtermLeavesNoOutputAndProgressIsReported) {
  TempDir dir;
  const std::string folder = longTumFolder(dir, 20000);
  const std::string out = dir.str("slow.ot"), log = dir.str("stderr.txt");
  const Interrupted run = interruptedMapBuild(
      {folder, "--octomap-exact", "--resolution", "0.01", "--threads", "1", "-o", out}, SIGTERM, 1500, log,
      "frames/s");  // once the first progress line is out, however slow the build (sanitizers)
  ASSERT_TRUE(run.exited);
  EXPECT_EQ(run.code, 1);
  EXPECT_FALSE(fs::exists(out));
  const std::string err = readAll(log);
  EXPECT_THAT(err, HasSubstr("/20000 frames,"));
  EXPECT_THAT(err, HasSubstr("frames/s"));
  for (const auto& e : fs::directory_iterator(dir.path())) {
    const auto name = e.path().filename();
    if (name != "rgbd_dataset_freiburg1_long" && name != "stderr.txt") ADD_FAILURE() << "left behind: " << e.path();
  }
}

// --continue: 5 frames saved as .ot, then continued with the next 5, give the 10-frame .ot byte
// for byte; maps it cannot continue are usage errors naming why.
TEST(MapBuildOptions, AVoxelMapContinuedFromItsOtIsTheWholeRunsMap) {
  // The voxel map (the default) written to .ot after 5 frames and continued with the next 5
  // gives the 10-frame run's .bt, .ot and .pcd byte for byte: .ot keeps every log-odds, and the
  // hit counts it lacks decide nothing without colour.
  TempDir dir;
  const auto first = mapBuild({shippedTum(), "--count", "5", "-o", dir.str("first.ot")});
  ASSERT_EQ(first.code, 0) << first.err;
  const auto rest = mapBuild({shippedTum(), "--first", "5", "--continue", dir.str("first.ot"), "-o", dir.str("continued.ot"),
                              "-o", dir.str("continued.bt"), "-o", dir.str("continued.pcd")});
  ASSERT_EQ(rest.code, 0) << rest.err;
  const auto whole = mapBuild({shippedTum(), "-o", dir.str("whole.ot"), "-o", dir.str("whole.bt"), "-o", dir.str("whole.pcd")});
  ASSERT_EQ(whole.code, 0) << whole.err;
  // EXPECT_TRUE: a failure must not print megabytes of map bytes.
  EXPECT_TRUE(readAll(dir.str("continued.ot")) == readAll(dir.str("whole.ot")));
  EXPECT_TRUE(readAll(dir.str("continued.bt")) == readAll(dir.str("whole.bt")));
  EXPECT_TRUE(readAll(dir.str("continued.pcd")) == readAll(dir.str("whole.pcd")));
  EXPECT_TRUE(readAll(dir.str("first.ot")) != readAll(dir.str("whole.ot")));
}

TEST(MapBuildOptions, AVoxelMapContinuedFromItsVdbIsTheWholeRunsMap) {
  // .vdb keeps the voxel map whole (hit counts and colours too): 5 + 5 frames give the 10-frame
  // run's .vdb and .bt byte for byte, with colour.
  TempDir dir;
  const auto first = mapBuild({shippedTum(), "--colour", "--count", "5", "-o", dir.str("first.vdb")});
  ASSERT_EQ(first.code, 0) << first.err;
  const auto rest = mapBuild({shippedTum(), "--colour", "--first", "5", "--continue", dir.str("first.vdb"), "-o",
                              dir.str("continued.vdb"), "-o", dir.str("continued.ply")});
  ASSERT_EQ(rest.code, 0) << rest.err;
  const auto whole = mapBuild({shippedTum(), "--colour", "-o", dir.str("whole.vdb"), "-o", dir.str("whole.ply")});
  ASSERT_EQ(whole.code, 0) << whole.err;
  EXPECT_TRUE(readAll(dir.str("continued.vdb")) == readAll(dir.str("whole.vdb")));
  EXPECT_TRUE(readAll(dir.str("continued.ply")) == readAll(dir.str("whole.ply"))) << "colours continue exactly";
  EXPECT_TRUE(readAll(dir.str("first.vdb")) != readAll(dir.str("whole.vdb")));

  const auto other = mapBuild({shippedTum(), "--colour", "--prob-hit", "0.8", "--continue", dir.str("first.vdb"), "-o", dir.str("o.vdb")});
  EXPECT_EQ(other.code, 2);
  EXPECT_THAT(other.err, HasSubstr("probability"));
  const auto exact = mapBuild({shippedTum(), "--octomap-exact", "--continue", dir.str("first.vdb"), "-o", dir.str("e.ot")});
  EXPECT_EQ(exact.code, 2);
  EXPECT_THAT(exact.err, HasSubstr(".ot"));
  std::ofstream(dir.str("broken.vdb")) << "not a vdb at all, but long enough to hold a header of fifty-seven bytes";
  const auto broken = mapBuild({shippedTum(), "--continue", dir.str("broken.vdb"), "-o", dir.str("b.vdb")});
  EXPECT_NE(broken.code, 0);
  EXPECT_THAT(broken.err, HasSubstr("broken.vdb"));
}

TEST(MapBuildOptions, ContinueFromAnOtIsExact) {
  TempDir dir;
  const auto first = mapBuild({shippedTum(), "--octomap-exact", "--count", "5", "-o", dir.str("first.ot")});
  ASSERT_EQ(first.code, 0) << first.err;
  const auto rest = mapBuild({shippedTum(), "--octomap-exact", "--first", "5", "--continue", dir.str("first.ot"), "-o", dir.str("continued.ot"),
                              "-o", dir.str("continued.bt")});
  ASSERT_EQ(rest.code, 0) << rest.err;
  const auto whole = mapBuild({shippedTum(), "--octomap-exact", "-o", dir.str("whole.ot"), "-o", dir.str("whole.bt")});
  ASSERT_EQ(whole.code, 0) << whole.err;
  EXPECT_EQ(readAll(dir.str("continued.ot")), readAll(dir.str("whole.ot")));
  EXPECT_EQ(readAll(dir.str("continued.bt")), readAll(dir.str("whole.bt")));
  EXPECT_NE(readAll(dir.str("first.ot")), readAll(dir.str("whole.ot")));

  // A colour map needs a colour tree's .ot.
  const auto colour = mapBuild({shippedTum(), "--colour", "--continue", dir.str("first.ot"), "-o", dir.str("colour.ot")});
  EXPECT_NE(colour.code, 0);
  EXPECT_THAT(colour.err, HasSubstr("first.ot"));
  const auto coarse = mapBuild({shippedTum(), "--octomap-exact", "--resolution", "0.1", "--continue", dir.str("first.ot"), "-o", dir.str("c.bt")});
  EXPECT_EQ(coarse.code, 2);
  EXPECT_THAT(coarse.err, HasSubstr("resolution"));
  std::ofstream(dir.str("broken.ot")) << "# Octomap OcTree file\nid OcTree\nsize 5\nres 0.05\ndata\n";
  const auto broken = mapBuild({shippedTum(), "--octomap-exact", "--continue", dir.str("broken.ot"), "-o", dir.str("b.ot")});
  EXPECT_NE(broken.code, 0);
  EXPECT_THAT(broken.err, HasSubstr("broken.ot"));
}

// The range-uncertainty model reaches the colour octree from the command line (real TUM
// frames, σ from their stdError) and changes its tree; with --octomap-exact it is refused.
TEST(MapBuildOptions, RangeSensorModelOnTheColourOctree) {
  TempDir dir;
  const auto ranged = mapBuild({shippedTum(), "--count", "2", "--colour", "--sensor-model", "range", "-q", "-o", dir.str("r.ot")});
  ASSERT_EQ(ranged.code, 0) << ranged.err;
  const auto point = mapBuild({shippedTum(), "--count", "2", "--colour", "-q", "-o", dir.str("p.ot")});
  ASSERT_EQ(point.code, 0) << point.err;
  EXPECT_NE(readAll(dir.str("r.ot")), readAll(dir.str("p.ot")));
  const auto exact = mapBuild({shippedTum(), "--octomap-exact", "--sensor-model", "range", "-o", dir.str("x.bt")});
  EXPECT_EQ(exact.code, 2);
  EXPECT_THAT(exact.err, HasSubstr("exclude each other"));
}

// A relocated install: map-build looks for OpenVDB's module beside itself and in its
// ../lib/rangemap before the build tree, found through the kernel's name of the program (for
// code in the main program dladdr gives argv[0], which names no folder when run through PATH). A file there that is no module is an error naming it.
TEST(MapBuildOptions, OpenVdbsModuleIsLookedForBesideTheProgram) {
  test::TempDir dir;
  for (const std::string module_folder : {"bin", "lib/rangemap"}) {
    const std::filesystem::path root = dir.path() / module_folder.substr(0, 3);
    std::filesystem::create_directories(root / "bin");
    std::filesystem::create_directories(root / module_folder);
    std::filesystem::copy_file(MAP_BUILD, root / "bin" / "map-build", std::filesystem::copy_options::overwrite_existing);
    const std::filesystem::path fake = root / module_folder / "librangemap_vdb.so";
    std::ofstream(fake) << "not a shared object\n";
    // Run by its bare name through PATH, as an installed program is: argv[0] names no folder.
    const std::string cmd = "env -u RANGEMAP_VDB_MODULE PATH='" + (root / "bin").string() + ":/usr/bin:/bin' map-build '" +
                            shippedTum() + "' --count 1 -o '" + (root / "m.vdb").string() + "' 2>&1";
    FILE* p = ::popen(cmd.c_str(), "r");
    std::string err;
    char buf[4096];
    while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) err.append(buf, n);
    const int status = ::pclose(p);
    EXPECT_NE(status, 0) << module_folder;
    EXPECT_THAT(err, HasSubstr("m.vdb")) << module_folder;
    EXPECT_THAT(err, HasSubstr(std::filesystem::canonical(fake).string())) << module_folder;
    EXPECT_FALSE(std::filesystem::exists(root / "m.vdb"));
  }
}

// Outputs are written to temporaries beside them and renamed at the end; an error writing one
// names the output the user gave, not the temporary.
TEST(MapBuildOptions, AWriteErrorNamesTheOutputNotItsTemporary) {
  test::TempDir dir;
  const std::string fake = dir.str("librangemap_vdb.so");
  std::ofstream(fake) << "not a shared object\n";
  ::setenv("RANGEMAP_VDB_MODULE", fake.c_str(), 1);
  const auto run = mapBuild({shippedTum(), "--count", "1", "-o", dir.str("m.vdb")});
  ::unsetenv("RANGEMAP_VDB_MODULE");
  EXPECT_EQ(run.code, 1) << run.err;
  EXPECT_THAT(run.err, HasSubstr(dir.str("m.vdb") + ": "));
  EXPECT_THAT(run.err, Not(HasSubstr(".tmp")));
  EXPECT_FALSE(std::filesystem::exists(dir.str("m.vdb")));
}
