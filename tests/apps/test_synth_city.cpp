// synth-city: the same options give the same bytes, its scans look like a LiDAR's in a street,
// and map-build's tiled build of a city equals the one-process map (long rays across many tiles).
#include "MapBuildRunner.h"

#include <gmock/gmock.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

namespace rangemap::test {
namespace {

namespace fs = std::filesystem;

int synthCity(const std::vector<std::string>& args) {
  std::string cmd = std::string("'") + SYNTH_CITY + "'";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " 2>/dev/null";
  return std::system(cmd.c_str());
}

std::vector<float> readScan(const fs::path& path) {
  const std::string bytes = readAll(path.string());
  std::vector<float> v(bytes.size() / sizeof(float));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(float));
  return v;
}

TEST(SynthCity, TheSameOptionsGiveTheSameBytes) {
  const TempDir dir;
  ASSERT_EQ(synthCity({dir.str("a"), "--scans", "3", "--blocks", "2", "--azimuth-steps", "256", "--seed", "7"}), 0);
  ASSERT_EQ(synthCity({dir.str("b"), "--scans", "3", "--blocks", "2", "--azimuth-steps", "256", "--seed", "7"}), 0);
  ASSERT_EQ(synthCity({dir.str("c"), "--scans", "3", "--blocks", "2", "--azimuth-steps", "256", "--seed", "8"}), 0);
  std::size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir.path() / "a")) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), dir.path() / "a");
    EXPECT_EQ(readAll(e.path().string()), readAll((dir.path() / "b" / rel).string())) << rel;
    ++files;
  }
  EXPECT_EQ(files, 3u + 3u);  // three scans, times, calib, poses
  EXPECT_NE(readAll(dir.str("a/sequences/00/velodyne/000001.bin")), readAll(dir.str("c/sequences/00/velodyne/000001.bin")));
}

TEST(SynthCity, ScansSeeTheStreetAroundTheCar) {
  const TempDir dir;
  ASSERT_EQ(synthCity({dir.str("city"), "--scans", "2", "--blocks", "3"}), 0);
  const std::vector<float> scan = readScan(dir.path() / "city/sequences/00/velodyne/000000.bin");
  ASSERT_EQ(scan.size() % 4, 0u);
  const std::size_t n = scan.size() / 4;
  EXPECT_GT(n, 30000u);  // of 64 × 1024 rays, most return
  std::size_t ground = 0, above = 0;
  double farthest = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float x = scan[4 * i], y = scan[4 * i + 1], z = scan[4 * i + 2];
    farthest = std::max(farthest, double(std::sqrt(x * x + y * y + z * z)));
    ground += std::abs(z + 1.73f) < 0.03f;  // the street, 1.73 m below the sensor
    above += z > 1.0f;                       // walls and trees above the car
  }
  EXPECT_GT(ground, n / 3);
  EXPECT_GT(above, 100u);
  EXPECT_LE(farthest, 100.02);
  // map-build reads it as KITTI, poses from poses/00.txt.
  const auto r = mapBuild({dir.str("city/sequences/00"), "-o", dir.str("m.bt"), "--resolution", "0.2"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("2 frames used of 2 read"));
}

TEST(SynthCity, TiledBuildsOfACityEqualTheOneProcessMap) {
  const TempDir dir;
  ASSERT_EQ(synthCity({dir.str("city"), "--scans", "6", "--blocks", "2", "--azimuth-steps", "512", "--speed", "15"}), 0);
  const std::string seq = dir.str("city/sequences/00");
  for (const bool exact : {false, true}) {
    std::vector<std::string> one = {seq, "--resolution", "0.1", "--max-range", "45", "-q", "-o", dir.str("one.bt"), "-o", dir.str("one.ot")};
    if (exact) one.push_back("--octomap-exact");
    ASSERT_EQ(mapBuild(one).code, 0);
    for (const std::string& depth : exact ? std::vector<std::string>{"10"} : std::vector<std::string>{"7", "10"}) {
      std::vector<std::string> tiled = {seq, "--resolution", "0.1", "--max-range", "45", "-q", "-o", dir.str("t.bt"), "-o", dir.str("t.ot"),
                                        "--executor", "local", "--tile-depth", depth, "--groups", "3", "--workers", "2"};
      if (exact) tiled.push_back("--octomap-exact");
      const auto r = mapBuild(tiled);
      ASSERT_EQ(r.code, 0) << r.err;
      const std::string what = std::string(exact ? "--octomap-exact, " : "") + "depth " + depth;
      EXPECT_TRUE(readAll(dir.str("t.bt")) == readAll(dir.str("one.bt"))) << what << " .bt";
      EXPECT_TRUE(readAll(dir.str("t.ot")) == readAll(dir.str("one.ot"))) << what << " .ot";
    }
  }
}

}  // namespace
}  // namespace rangemap::test
