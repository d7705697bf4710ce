// Reading .bt and .ot back: OctoMap's own reader gives the same tree, writing again gives the same
// bytes, insertion continues exactly, and damaged files are FileErrors naming file and offset.
#include <DataPaths.h>
#include <TumFrames.h>

#include <rangemap/files/FileError.h>
#include <rangemap/maps/io/OctreeFiles.h>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

using namespace rangemap;
namespace fs = std::filesystem;

namespace {

std::string bytesOf(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const fs::path& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("rangemap-octree-files-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

OctreeOptions options() {
  OctreeOptions o;
  o.occupancy.resolution = 0.05;
  return o;
}

template <class Map>
Map tumMap(int first, int count, Map map) {
  const auto scans = test::tumScans();
  for (int k = first; k < first + count; ++k) map.insertScan(scans[std::size_t(k)]);
  return map;
}

TEST(OctreeFiles, OtRoundTripKeepsEveryByteAndContinuesExactly) {
  const fs::path half = scratch("half.ot"), whole = scratch("whole.ot"), continued = scratch("continued.ot");
  io::writeOt(tumMap(0, 5, OccupancyOctree(options())), half.string());
  io::writeOt(tumMap(0, 10, OccupancyOctree(options())), whole.string());
  OccupancyOctree loaded = io::readOt(half.string(), options());
  const fs::path again = scratch("again.ot");
  io::writeOt(loaded, again.string());
  EXPECT_EQ(bytesOf(again), bytesOf(half));
  // 5 frames saved, loaded and continued with the next 5 is the 10-frame map, byte for byte.
  io::writeOt(tumMap(5, 5, std::move(loaded)), continued.string());
  EXPECT_EQ(bytesOf(continued), bytesOf(whole));
}

TEST(OctreeFiles, BtRoundTripAndOctoMapsOwnReader) {
  const fs::path bt = scratch("map.bt"), again = scratch("again.bt");
  io::writeBt(tumMap(0, 10, OccupancyOctree(options())), bt.string());
  const OccupancyOctree loaded = io::readBt(bt.string(), options());
  octomap::OcTree reference(0.1);
  ASSERT_TRUE(reference.readBinary(bt.string()));
  EXPECT_EQ(loaded.octree().size(), reference.size());
  EXPECT_EQ(loaded.resolution(), reference.getResolution());
  io::writeBt(loaded, again.string());
  EXPECT_EQ(bytesOf(again), bytesOf(bt));
  std::ostringstream a, b;
  loaded.octree().write(a);
  reference.write(b);
  EXPECT_EQ(a.str(), b.str()) << "every node's log-odds as OctoMap's own readBinary sets them";
}

TEST(OctreeFiles, ColourOtRoundTrip) {
  auto scans = test::tumScans();
  ColourOctree map(options());
  for (auto& scan : scans) {
    scan.colours.assign(scan.size(), RGB8{200, 100, 50});
    map.insertScan(scan);
  }
  const fs::path ot = scratch("colour.ot"), again = scratch("colour-again.ot");
  io::writeOt(map, ot.string());
  const ColourOctree loaded = io::readColourOt(ot.string(), options());
  io::writeOt(loaded, again.string());
  EXPECT_EQ(bytesOf(again), bytesOf(ot));
  EXPECT_THROW(io::readOt(ot.string(), options()), FileError);  // a ColorOcTree, not an OcTree
  try {
    io::readOt(ot.string(), options());
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("readColourOt"), std::string::npos) << e.what();
  }
}

TEST(OctreeFiles, OctoMapsPublishedMapsReadAsOctoMapReadsThem) {
  const fs::path folder = test::sharedData("octomap_maps");
  if (!fs::is_directory(folder)) GTEST_SKIP() << "shared OctoMap maps not found at " << folder;
  for (const char* name : {"fr_078_tidyup.bt", "fr_079.bt"}) {
    const fs::path path = folder / name;
    const OccupancyOctree loaded = io::readBt(path.string());
    octomap::OcTree reference(0.1);
    ASSERT_TRUE(reference.readBinary(path.string())) << name;
    EXPECT_EQ(loaded.octree().size(), reference.size()) << name;
    std::ostringstream a, b;
    loaded.octree().writeBinaryConst(a);
    reference.writeBinaryConst(b);
    EXPECT_EQ(a.str(), b.str()) << name;
    EXPECT_EQ(loaded.stateAt(Eigen::Vector3d(0, 0, 0)), loaded.stateAt(Eigen::Vector3d(0.001, 0.001, 0.001)));
  }
}

/// Every damaged copy is read or refused with a FileError naming the file; nothing else happens.
void expectReadOrFileError(const fs::path& path, bool bt) {
  try {
    if (bt) {
      io::readBt(path.string());
    } else {
      io::readOt(path.string());
    }
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), path.string());
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos);
  }
}

TEST(OctreeFiles, TruncatedAndBitFlippedFilesAreFileErrors) {
  for (const bool bt : {true, false}) {
    const fs::path good = scratch(bt ? "good.bt" : "good.ot"), bad = scratch(bt ? "bad.bt" : "bad.ot");
    const OccupancyOctree map = tumMap(0, 2, OccupancyOctree(options()));
    bt ? io::writeBt(map, good.string()) : io::writeOt(map, good.string());
    const std::string bytes = bytesOf(good);
    for (std::size_t cut = 0; cut < bytes.size(); cut += bytes.size() / 97 + 1) {
      writeBytes(bad, bytes.substr(0, cut));
      EXPECT_THROW(bt ? io::readBt(bad.string()) : io::readOt(bad.string()), FileError) << "cut at " << cut;
    }
    std::mt19937 rng(bt ? 1 : 2);
    for (int trial = 0; trial < 200; ++trial) {
      std::string flipped = bytes;
      for (int k = 0; k < 3; ++k) flipped[rng() % flipped.size()] ^= static_cast<char>(1u << (rng() % 8));
      writeBytes(bad, flipped);
      expectReadOrFileError(bad, bt);
    }
  }
}

TEST(OctreeFiles, HostileHeadersAndTreesNameTheOffset) {
  const fs::path bad = scratch("hostile.bt");
  const std::string header = "# Octomap OcTree binary file\nid OcTree\nsize 99999999999\nres 0.05\ndata\n";
  writeBytes(bad, header + std::string("\x01\x00", 2));  // one free child: 2 nodes, not 1e11
  try {
    io::readBt(bad.string());
    FAIL() << "a node count the data does not hold was accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("99999999999"), std::string::npos) << e.what();
  }
  // A chain of inner nodes deeper than OctoMap's 16 levels (OctoMap's reader would recurse past its keys).
  std::string chain;
  for (int depth = 0; depth < 20; ++depth) chain += std::string("\x03\x00", 2);
  writeBytes(bad, "# Octomap OcTree binary file\nid OcTree\nsize 21\nres 0.05\ndata\n" + chain);
  try {
    io::readBt(bad.string());
    FAIL() << "a tree deeper than 16 levels was accepted";
  } catch (const FileError& e) {
    ASSERT_TRUE(e.offset().has_value());
    EXPECT_NE(std::string(e.what()).find("leaf level"), std::string::npos) << e.what();
  }
  for (const std::string& text : {std::string("not an octree\n"), std::string("# Octomap OcTree binary file\nid OcTree\nsize 1\n"),
                                  std::string("# Octomap OcTree binary file\nid OcTreeStamped\nsize 1\nres 0.1\ndata\n\x01\x00"),
                                  std::string("# Octomap OcTree binary file\nid OcTree\nsize 1\nres -1\ndata\n")}) {
    writeBytes(bad, text);
    EXPECT_THROW(io::readBt(bad.string()), FileError) << text;
  }
  EXPECT_THROW(io::readBt(scratch("missing.bt").string()), FileError);
}

}  // namespace
