// The voxel map's OpenVDB file: bit-for-bit round trips, continued insertion, and damaged or
// foreign files refused with a FileError naming the file (OpenVDB's reader runs in a child).
#include <TestData.h>
#include <TumFrames.h>

#include <rangemap/files/FileError.h>
#include <rangemap/maps/io/VdbFile.h>

#include <gtest/gtest.h>
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <tuple>

using namespace rangemap;

namespace {

using Dump = std::map<std::tuple<int, int, int>, std::tuple<float, int, int>>;

Dump dump(const VoxelMap& map) {
  Dump out;
  map.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) {
    const auto c = map.colourOf(i);
    out[{i.x(), i.y(), i.z()}] = {v.log_odds, v.hit_count, c ? c->r | c->g << 8 | c->b << 16 : -1};
  });
  return out;
}

std::vector<Scan> colouredScans() {
  std::vector<Scan> scans = test::tumScans({10, 2, 0.05f});
  for (Scan& scan : scans) {
    for (const Eigen::Vector3f& p : scan.points) {
      scan.colours.push_back(RGB8{std::uint8_t(int(p.x() * 200) & 255), std::uint8_t(int(p.y() * 200) & 255), 90});
    }
  }
  return scans;
}

VoxelMapOptions colourOptions() {
  VoxelMapOptions o;
  o.occupancy.resolution = 0.05;
  o.occupancy.prob_hit = 0.75;
  o.colour = true;
  return o;
}

void expectSameOptions(const VoxelMapOptions& a, const VoxelMapOptions& b) {
  EXPECT_EQ(a.occupancy.resolution, b.occupancy.resolution);
  EXPECT_EQ(a.occupancy.max_range_m, b.occupancy.max_range_m);
  EXPECT_EQ(a.occupancy.prob_hit, b.occupancy.prob_hit);
  EXPECT_EQ(a.occupancy.prob_miss, b.occupancy.prob_miss);
  EXPECT_EQ(a.occupancy.clamp_min, b.occupancy.clamp_min);
  EXPECT_EQ(a.occupancy.clamp_max, b.occupancy.clamp_max);
  EXPECT_EQ(a.occupancy.occupancy_threshold, b.occupancy.occupancy_threshold);
  EXPECT_EQ(a.occupancy.sensor_model, b.occupancy.sensor_model);
  EXPECT_EQ(a.occupancy.sigma_extent, b.occupancy.sigma_extent);
  EXPECT_EQ(a.discretize, b.discretize);
  EXPECT_EQ(a.colour, b.colour);
  EXPECT_EQ(a.insertion, b.insertion);
}

}  // namespace

TEST(VdbFile, WriteThenReadIsTheSameMapBitForBit) {
  const std::vector<Scan> scans = colouredScans();
  const Eigen::Vector3d origin(651234.123456789, 5789012.987654321, -12.25);  // UTM-sized: double matters
  VoxelMap map(colourOptions(), origin);
  for (int k = 0; k < 5; ++k) map.insertScan(scans[std::size_t(k)]);
  test::TempDir dir;
  io::writeVdb(map, dir.str("map.vdb"));
  const VoxelMap read = io::readVdb(dir.str("map.vdb"));
  const Dump expected = dump(map);
  EXPECT_TRUE(dump(read) == expected) << "voxels, log-odds, hit counts or colours differ";
  EXPECT_GT(expected.size(), 10000u);
  EXPECT_EQ(read.mapOrigin(), origin);
  expectSameOptions(read.options(), map.options());
  EXPECT_EQ(read.blockCount(), map.blockCount());
  EXPECT_EQ(read.knownBox().lo, map.knownBox().lo);
  EXPECT_EQ(read.knownBox().hi, map.knownBox().hi);
  int hits = 0;
  for (const auto& [key, value] : expected) hits = std::max(hits, std::get<1>(value));
  EXPECT_GT(hits, 1) << "the hit counts are exercised";

  // Continued insertion gives the map of the uninterrupted run.
  VoxelMap continued = io::readVdb(dir.str("map.vdb"));
  for (int k = 5; k < 10; ++k) {
    map.insertScan(scans[std::size_t(k)]);
    continued.insertScan(scans[std::size_t(k)]);
  }
  EXPECT_TRUE(dump(continued) == dump(map));
}

TEST(VdbFile, KeepsEveryOptionAndAnEmptyMap) {
  VoxelMapOptions o;
  o.occupancy.resolution = 0.2;
  o.occupancy.sensor_model = SensorModel::range_uncertainty;
  o.occupancy.sigma_extent = 3.0;
  o.occupancy.max_range_m = 12.5;
  o.discretize = false;
  o.insertion = VoxelInsertion::projective;
  const VoxelMap empty(o, Eigen::Vector3d(1, 2, 3));
  test::TempDir dir;
  io::writeVdb(empty, dir.str("empty.vdb"));
  const VoxelMap read = io::readVdb(dir.str("empty.vdb"), 1);
  expectSameOptions(read.options(), o);
  EXPECT_EQ(read.options().threads, 1);
  EXPECT_EQ(read.knownVoxelCount(), 0u);
  EXPECT_EQ(read.mapOrigin(), Eigen::Vector3d(1, 2, 3));
}

TEST(VdbFile, DamagedFilesAreAFileErrorNamingTheFile) {
  VoxelMap map(colourOptions());
  map.insertScan(colouredScans()[0]);
  test::TempDir dir;
  io::writeVdb(map, dir.str("good.vdb"));
  const std::string good = test::readFileBytes(dir.str("good.vdb"));
  std::mt19937 random(7);
  std::size_t refused = 0, read = 0;
  auto attempt = [&](const std::string& bytes) {
    test::writeFileBytes(dir.str("bad.vdb"), bytes);
    try {
      const VoxelMap m = io::readVdb(dir.str("bad.vdb"));
      ++read;  // a flip in a value or padding can leave a readable map
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.vdb"), std::string::npos) << e.what();
      ++refused;
    }
  };
  for (std::size_t cut : {std::size_t(0), std::size_t(7), std::size_t(30), std::size_t(60), good.size() / 3, good.size() - 1}) {
    attempt(good.substr(0, cut));
  }
  for (int k = 0; k < 24; ++k) {
    std::string flipped = good;
    flipped[std::uniform_int_distribution<std::size_t>(0, good.size() - 1)(random)] ^= char(1 << (k % 8));
    attempt(flipped);
  }
  EXPECT_GE(refused, 6u) << "every truncated file is refused";
  EXPECT_EQ(refused + read, 30u);
}

TEST(VdbFile, AFileOnWhichOpenVdbSpinsForEverIsRefusedInSeconds) {
  // Found by fuzz_vdb: OpenVDB's reader loops for ever on it. The child's CPU-time limit ends
  // it and the parent says so; nothing is left running.
  const auto path = test::projectData("../tests/fuzz/regressions/vdb/reader-spins-for-ever.vdb");
  try {
    io::readVdb(path.string());
    FAIL() << "the file was read";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("reader-spins-for-ever.vdb"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("OpenVDB's reader"), std::string::npos) << e.what();
  }
}

TEST(VdbFile, AVdbOfOtherGridsOrNoVdbIsRefused) {
  test::TempDir dir;
  openvdb::initialize();
  auto density = openvdb::FloatGrid::create(0.0f);
  density->setName("density");
  density->getAccessor().setValue(openvdb::Coord(1, 2, 3), 0.5f);
  {
    std::ofstream out(dir.str("foreign.vdb"), std::ios::binary);
    openvdb::io::Stream(out).write(openvdb::GridCPtrVec{density});
  }
  try {
    io::readVdb(dir.str("foreign.vdb"));
    FAIL() << "a .vdb without rangemap's grids was read";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("log_odds"), std::string::npos) << e.what();
  }
  test::writeFileBytes(dir.str("text.vdb"), "# Octomap OcTree file\nid OcTree\n" + std::string(100, 'x'));
  try {
    io::readVdb(dir.str("text.vdb"));
    FAIL() << "a text file was read as .vdb";
  } catch (const FileError& e) {
    EXPECT_EQ(e.offset(), 0u);
    EXPECT_NE(std::string(e.what()).find("magic"), std::string::npos) << e.what();
  }
  EXPECT_THROW(io::readVdb(dir.str("missing.vdb")), FileError);
}

// OpenVDB's half lives in a module loaded on the first .vdb (its relocations cost every process
// tens of milliseconds at start-up otherwise). Each check runs in a fresh process of its own.
TEST(VdbFile, OpenVdbsModuleLoadsOnTheFirstVdbOnly) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        if (test::processHolds("librangemap_vdb.so")) std::exit(1);
        test::TempDir dir;
        io::writeVdb(VoxelMap(colourOptions()), dir.str("map.vdb"));
        std::exit(test::processHolds("librangemap_vdb.so") ? 0 : 2);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(VdbFile, AModuleThatCannotLoadIsAFileErrorNamingTheFile) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  test::TempDir dir;
  const std::string fake = dir.str("not-a-module.so");
  std::ofstream(fake) << "not a shared object\n";
  EXPECT_EXIT(
      {
        ::setenv("RANGEMAP_VDB_MODULE", fake.c_str(), 1);
        try {
          io::writeVdb(VoxelMap(colourOptions()), dir.str("map.vdb"));
        } catch (const FileError& e) {
          std::fprintf(stderr, "%s\n", e.what());
          std::exit(std::filesystem::exists(dir.str("map.vdb")) ? 4 : 3);
        }
        std::exit(0);
      },
      ::testing::ExitedWithCode(3), "map\\.vdb.*cannot load OpenVDB's module .*not-a-module\\.so");
}
