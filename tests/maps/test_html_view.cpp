// The 3D view's file: the map's data and three.js embedded, the budget honoured, three.js missing
// named. (That the page renders in a browser is tested end to end in tests/apps.)
#include <TestData.h>
#include <TumFrames.h>

#include <rangemap/files/FileError.h>
#include <rangemap/maps/VoxelCloud.h>
#include <rangemap/maps/io/HtmlView.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <cstdlib>

using namespace rangemap;
namespace fs = std::filesystem;

namespace {

/// The number after "name": in the page's data, or -1.
long field(const std::string& page, const std::string& name) {
  const std::string key = "\"" + name + "\":";
  const std::size_t at = page.find(key);
  EXPECT_NE(at, std::string::npos) << name;
  return at == std::string::npos ? -1 : std::strtol(page.c_str() + at + key.size(), nullptr, 10);
}

bool threeJsInstalled() { return fs::exists("/usr/share/javascript/three/three.min.js") || std::getenv("RANGEMAP_THREE_JS"); }

VoxelMap tumVoxels() {
  VoxelMapOptions o;
  o.occupancy.resolution = 0.05;
  VoxelMap map(o);
  for (const Scan& s : test::tumScans()) map.insertScan(s);
  return map;
}

TEST(HtmlView, EmbedsTheMapAndThreeJs) {
  const test::TempDir dir;
  if (!threeJsInstalled()) GTEST_SKIP() << "three.js (Debian libjs-three) not installed";
  const VoxelMap map = tumVoxels();
  io::MapView view = io::mapViewOf(map);
  std::size_t occupied = 0;
  map.forEachKnownVoxel([&](const VoxelIndex&, const Voxel& v) { occupied += map.isOccupied(v); });
  ASSERT_EQ(view.occupied.size(), occupied);
  ASSERT_EQ(view.occupied.size() + view.free.size(), map.knownVoxelCount());
  view.trajectory = {{1.3, 0.6, 1.5}};
  view.statistics = {{"title</script><script>alert(1)", "value"}};
  const fs::path path = (dir.path() / "view.html");
  io::writeHtmlView(view, path.string());
  const std::string page = test::readFileBytes(path);
  EXPECT_EQ(field(page, "voxels"), long(occupied));
  EXPECT_EQ(field(page, "level"), 0);
  EXPECT_NE(page.find("THREE.OrbitControls"), std::string::npos);
  EXPECT_NE(page.find("window.RANGEMAP_VIEW"), std::string::npos);
  // A label cannot end the data script: '<' is escaped.
  EXPECT_EQ(page.find("title</script>"), std::string::npos);
  EXPECT_NE(page.find("title\\u003c/script>"), std::string::npos);
  EXPECT_EQ(page.find("<script src"), std::string::npos) << "the page must not load anything";
}

TEST(HtmlView, AboveTheBudgetShowsACoarserLevel) {
  const test::TempDir dir;
  if (!threeJsInstalled()) GTEST_SKIP() << "three.js (Debian libjs-three) not installed";
  const io::MapView view = io::mapViewOf(tumVoxels());
  io::HtmlViewOptions options;
  options.voxel_budget = view.occupied.size() / 5;
  const fs::path path = (dir.path() / "coarse.html");
  io::writeHtmlView(view, path.string(), options);
  const std::string page = test::readFileBytes(path);
  EXPECT_EQ(field(page, "voxels"), long(view.occupied.size()));
  EXPECT_GE(field(page, "level"), 1);
  // The occupied cells' base64 Int32 indices: 16 characters per cell.
  const std::string key = "\"occupied\":{\"index\":\"";
  const std::size_t begin = page.find(key);
  ASSERT_NE(begin, std::string::npos);
  const std::size_t length = page.find('"', begin + key.size()) - (begin + key.size());
  EXPECT_LE(length / 16, options.voxel_budget);
  EXPECT_GT(length, 0u);
}

TEST(HtmlView, MissingThreeJsIsNamed) {
  const test::TempDir dir;
  io::HtmlViewOptions options;
  options.three_js_dir = "/nonexistent/three";
  const fs::path path = (dir.path() / "missing.html");
  try {
    io::writeHtmlView(io::MapView{}, path.string(), options);
    FAIL() << "wrote a page without three.js";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("libjs-three"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/nonexistent/three/three.min.js"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
}

TEST(HtmlView, OctreeLeavesKeepTheirLevel) {
  OctreeOptions o;
  o.occupancy.resolution = 0.05;
  OccupancyOctree tree(o);
  for (const Scan& s : test::tumScans()) tree.insertScan(s);
  const io::MapView view = io::mapViewOf(tree);
  EXPECT_EQ(view.occupied.size() + view.free.size(), tree.leafCount());
  std::uint64_t voxels = 0;
  for (const auto& c : view.occupied) voxels += std::uint64_t{1} << (3 * c.level);
  EXPECT_EQ(voxels, occupiedVoxelCentres(tree).points.size());
  for (const auto& c : view.occupied) {
    const Eigen::Vector3d centre = (c.first.cast<double>().array() + 0.5 * double(1 << c.level)) * 0.05;
    ASSERT_EQ(tree.stateAt(centre), Occupancy::occupied);
  }
}

}  // namespace
