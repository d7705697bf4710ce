// Reading .bt and .ot back: OctoMap's own reader gives the same tree, writing again gives the same
// bytes, insertion continues exactly, and damaged files are FileErrors naming file and offset.
#include <DataPaths.h>
#include <TestData.h>
#include <TumFrames.h>

#include <rangemap/files/FileError.h>
#include <rangemap/maps/io/OctreeFiles.h>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

using namespace rangemap;
namespace fs = std::filesystem;

namespace {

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
  const test::TempDir dir;
  const fs::path half = (dir.path() / "half.ot"), whole = (dir.path() / "whole.ot"), continued = (dir.path() / "continued.ot");
  const OccupancyOctree five = tumMap(0, 5, OccupancyOctree(options()));
  io::writeOt(five, half.string());
  std::ostringstream theirs;
  ASSERT_TRUE(five.octree().write(theirs));
  EXPECT_EQ(test::readFileBytes(half), theirs.str()) << "the bytes of OctoMap's own AbstractOcTree::write";
  io::writeOt(tumMap(0, 10, OccupancyOctree(options())), whole.string());
  OccupancyOctree loaded = io::readOt(half.string(), options());
  const fs::path again = (dir.path() / "again.ot");
  io::writeOt(loaded, again.string());
  EXPECT_EQ(test::readFileBytes(again), test::readFileBytes(half));
  // 5 frames saved, loaded and continued with the next 5 is the 10-frame map, byte for byte.
  io::writeOt(tumMap(5, 5, std::move(loaded)), continued.string());
  EXPECT_EQ(test::readFileBytes(continued), test::readFileBytes(whole));
}

TEST(OctreeFiles, BtRoundTripAndOctoMapsOwnReader) {
  const test::TempDir dir;
  const fs::path bt = (dir.path() / "map.bt"), again = (dir.path() / "again.bt");
  io::writeBt(tumMap(0, 10, OccupancyOctree(options())), bt.string());
  const OccupancyOctree loaded = io::readBt(bt.string(), options());
  octomap::OcTree reference(0.1);
  ASSERT_TRUE(reference.readBinary(bt.string()));
  EXPECT_EQ(loaded.octree().size(), reference.size());
  EXPECT_EQ(loaded.resolution(), reference.getResolution());
  io::writeBt(loaded, again.string());
  EXPECT_EQ(test::readFileBytes(again), test::readFileBytes(bt));
  std::ostringstream a, b;
  loaded.octree().write(a);
  reference.write(b);
  EXPECT_EQ(a.str(), b.str()) << "every node's log-odds as OctoMap's own readBinary sets them";
}

/// OctoMap's writeBinary bytes of a copy (writeBinary makes the tree maximum-likelihood and
/// prunes it first; it prints " done." on standard error, which is dropped).
template <class Tree>
std::string writeBinaryOfACopy(const Tree& tree) {
  Tree copy(tree);
  std::ostringstream out;
  testing::internal::CaptureStderr();
  EXPECT_TRUE(copy.writeBinary(out));
  (void)testing::internal::GetCapturedStderr();
  return out.str();
}

// writeBt gives the bytes of OctoMap's own writeBinary, for both tree classes, without changing
// the tree and without the " done." that OctoMap prints on standard error.
TEST(OctreeFiles, BtIsOctoMapsWriteBinaryAndSilent) {
  const test::TempDir dir;
  const OccupancyOctree plain = tumMap(0, 3, OccupancyOctree(options()));
  const ColourOctree colour = tumMap(0, 3, ColourOctree(options()));
  std::ostringstream before;
  plain.octree().write(before);
  const fs::path plain_bt = dir.path() / "plain.bt", colour_bt = dir.path() / "colour.bt";
  testing::internal::CaptureStderr();
  io::writeBt(plain, plain_bt.string());
  io::writeBt(colour, colour_bt.string());
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(test::readFileBytes(plain_bt), writeBinaryOfACopy(plain.octree()));
  EXPECT_EQ(test::readFileBytes(colour_bt), writeBinaryOfACopy(colour.octree()));
  std::ostringstream after;
  plain.octree().write(after);
  EXPECT_TRUE(before.str() == after.str()) << "the map itself is not made maximum-likelihood";
  std::ostringstream as_it_stands;
  plain.octree().writeBinaryConst(as_it_stands);
  EXPECT_LT(test::readFileBytes(plain_bt).size(), as_it_stands.str().size()) << "pruned beyond the tree as it stands";
}

// OctoMap prunes level by level from the deepest and stops after the first level where nothing
// collapses, so a node whose children became equal only by being made maximum-likelihood
// collapses only when every level below it collapsed something. Both sides of that rule.
TEST(OctreeFiles, BtPrunesAsOctoMapsPruneStops) {
  const test::TempDir dir;
  for (const bool deeper_collapse : {false, true}) {
    octomap::OcTree tree(0.05);
    // A node of 4x4x4 voxels, all free, one 2x2x2 corner updated twice: each 2x2x2 prunes while it
    // is updated, the 4x4x4 node stays inner (its children's log-odds differ) until made ML.
    for (int x = 0; x < 4; ++x)
      for (int y = 0; y < 4; ++y)
        for (int z = 0; z < 4; ++z) {
          const octomap::OcTreeKey k(32768 + x, 32768 + y, 32768 + z);
          tree.updateNode(k, false);
          if (x < 2 && y < 2 && z < 2) tree.updateNode(k, false);
        }
    if (deeper_collapse) {
      // Elsewhere, a 2x2x2 node whose voxels differ (free once or twice): it collapses at the
      // deepest level once made ML, so pruning goes on to the level above.
      for (int i = 0; i < 8; ++i) {
        const octomap::OcTreeKey k(40000 + (i & 1), 40000 + ((i >> 1) & 1), 40000 + ((i >> 2) & 1));
        tree.updateNode(k, false);
        if (i == 0) tree.updateNode(k, false);
      }
    }
    const fs::path as_written = dir.path() / "as_written.bt", ours = dir.path() / "ours.bt";
    std::ofstream(as_written, std::ios::binary) << [&] {
      std::ostringstream os;
      testing::internal::CaptureStderr();
      tree.writeBinaryConst(os);
      (void)testing::internal::GetCapturedStderr();
      return os.str();
    }();
    io::writeBt(io::readBt(as_written.string(), options()), ours.string());
    octomap::OcTree read(0.05);
    ASSERT_TRUE(read.readBinary(as_written.string()));
    EXPECT_EQ(test::readFileBytes(ours), writeBinaryOfACopy(read)) << (deeper_collapse ? "pruning goes on" : "pruning stops at once");
  }
}

// Trees of random clouds at several resolutions and sensor models: writeBt is writeBinary.
TEST(OctreeFiles, BtOfRandomTreesIsOctoMapsWriteBinary) {
  const test::TempDir dir;
  std::mt19937 rng(17);
  for (int trial = 0; trial < 12; ++trial) {
    OctreeOptions o;
    o.occupancy.resolution = std::array{0.05, 0.1, 0.2, 0.5}[std::size_t(trial % 4)];
    o.occupancy.prob_hit = 0.6 + 0.05 * (trial % 3);
    OccupancyOctree map(o);
    std::uniform_real_distribution<float> u(-4.0f, 4.0f);
    for (int s = 0; s < 1 + trial % 4; ++s) {
      Scan scan;
      scan.origin = Eigen::Vector3f(u(rng) / 4, u(rng) / 4, u(rng) / 8);
      for (int i = 0; i < 400 + 300 * trial; ++i) scan.points.emplace_back(u(rng), u(rng), u(rng) / 2);
      map.insertScan(scan);
    }
    const fs::path bt = dir.path() / "random.bt";
    io::writeBt(map, bt.string());
    ASSERT_TRUE(test::readFileBytes(bt) == writeBinaryOfACopy(map.octree())) << "trial " << trial;
  }
}

TEST(OctreeFiles, ColourOtRoundTrip) {
  const test::TempDir dir;
  auto scans = test::tumScans();
  ColourOctree map(options());
  for (auto& scan : scans) {
    scan.colours.assign(scan.size(), RGB8{200, 100, 50});
    map.insertScan(scan);
  }
  const fs::path ot = (dir.path() / "colour.ot"), again = (dir.path() / "colour-again.ot");
  io::writeOt(map, ot.string());
  std::ostringstream theirs;
  ASSERT_TRUE(map.octree().write(theirs));
  EXPECT_EQ(test::readFileBytes(ot), theirs.str()) << "the bytes of OctoMap's own AbstractOcTree::write";
  const ColourOctree loaded = io::readColourOt(ot.string(), options());
  io::writeOt(loaded, again.string());
  EXPECT_EQ(test::readFileBytes(again), test::readFileBytes(ot));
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
  const test::TempDir dir;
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
    const fs::path again = dir.path() / name;
    io::writeBt(loaded, again.string());
    EXPECT_TRUE(test::readFileBytes(again) == writeBinaryOfACopy(reference)) << name << ": writeBinary's bytes";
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
  const test::TempDir dir;
  for (const bool bt : {true, false}) {
    const fs::path good = (dir.path() / (bt ? "good.bt" : "good.ot")), bad = (dir.path() / (bt ? "bad.bt" : "bad.ot"));
    const OccupancyOctree map = tumMap(0, 2, OccupancyOctree(options()));
    bt ? io::writeBt(map, good.string()) : io::writeOt(map, good.string());
    const std::string bytes = test::readFileBytes(good);
    for (std::size_t cut = 0; cut < bytes.size(); cut += bytes.size() / 97 + 1) {
      test::writeFileBytes(bad, bytes.substr(0, cut));
      EXPECT_THROW(bt ? io::readBt(bad.string()) : io::readOt(bad.string()), FileError) << "cut at " << cut;
    }
    std::mt19937 rng(bt ? 1 : 2);
    for (int trial = 0; trial < 200; ++trial) {
      std::string flipped = bytes;
      for (int k = 0; k < 3; ++k) flipped[rng() % flipped.size()] ^= static_cast<char>(1u << (rng() % 8));
      test::writeFileBytes(bad, flipped);
      expectReadOrFileError(bad, bt);
    }
  }
}

TEST(OctreeFiles, HostileHeadersAndTreesNameTheOffset) {
  const test::TempDir dir;
  const fs::path bad = (dir.path() / "hostile.bt");
  const std::string header = "# Octomap OcTree binary file\nid OcTree\nsize 99999999999\nres 0.05\ndata\n";
  test::writeFileBytes(bad, header + std::string("\x01\x00", 2));  // one free child: 2 nodes, not 1e11
  try {
    io::readBt(bad.string());
    FAIL() << "a node count the data does not hold was accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("99999999999"), std::string::npos) << e.what();
  }
  // A chain of inner nodes deeper than OctoMap's 16 levels (OctoMap's reader would recurse past its keys).
  std::string chain;
  for (int depth = 0; depth < 20; ++depth) chain += std::string("\x03\x00", 2);
  test::writeFileBytes(bad, "# Octomap OcTree binary file\nid OcTree\nsize 21\nres 0.05\ndata\n" + chain);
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
    test::writeFileBytes(bad, text);
    EXPECT_THROW(io::readBt(bad.string()), FileError) << text;
  }
  EXPECT_THROW(io::readBt((dir.path() / "missing.bt").string()), FileError);
}

}  // namespace

// A map at UTM-scale coordinates keeps its double-precision origin through .bt and .ot (a header
// comment OctoMap skips): rangemap's readers restore it, OctoMap's own readers read the same
// tree, and writing again gives the same bytes. A map at the origin writes no comment.
TEST(OctreeFiles, MapOriginSurvivesEveryOctreeFile) {
  const test::TempDir dir;
  const Eigen::Vector3d utm(4512345.678901234, 5400123.25, 312.0625);
  const auto path = [&](const char* name) { return (dir.path() / name).string(); };
  const OccupancyOctree tree = tumMap(0, 3, OccupancyOctree(options(), utm));
  io::writeBt(tree, path("m.bt"));
  io::writeOt(tree, path("m.ot"));
  io::writeOt(tumMap(0, 3, ColourOctree(options(), utm)), path("c.ot"));
  VoxelMapOptions vo;
  vo.occupancy = options().occupancy;
  VoxelMap voxels(vo, utm);
  for (const Scan& s : test::tumScans()) voxels.insertScan(s);
  io::writeBt(voxels, path("v.bt"));
  io::writeOt(voxels, path("v.ot"));
  for (const char* name : {"m.bt", "m.ot", "c.ot", "v.bt", "v.ot"}) {
    SCOPED_TRACE(name);
    EXPECT_NE(test::readFileBytes(path(name)).find("# rangemap map_origin 4512345.67890123"), std::string::npos);
    std::unique_ptr<octomap::AbstractOcTree> theirs(std::string(name).ends_with(".bt") ? nullptr : octomap::AbstractOcTree::read(path(name)));
    octomap::OcTree binary(0.1);
    EXPECT_TRUE(std::string(name).ends_with(".bt") ? binary.readBinary(path(name)) : theirs != nullptr);
  }
  const OccupancyOctree bt = io::readBt(path("m.bt"), options()), ot = io::readOt(path("m.ot"), options());
  const ColourOctree colour = io::readColourOt(path("c.ot"), options());
  EXPECT_EQ(bt.mapOrigin(), utm);
  EXPECT_EQ(ot.mapOrigin(), utm);
  EXPECT_EQ(colour.mapOrigin(), utm);
  EXPECT_EQ(io::readBt(path("v.bt"), options()).mapOrigin(), utm);
  io::writeOt(ot, path("again.ot"));
  EXPECT_EQ(test::readFileBytes(path("again.ot")), test::readFileBytes(path("m.ot")));
  io::writeBt(tumMap(0, 1, OccupancyOctree(options())), path("zero.bt"));
  EXPECT_EQ(test::readFileBytes(path("zero.bt")).find("rangemap"), std::string::npos);
  EXPECT_EQ(io::readBt(path("zero.bt"), options()).mapOrigin(), Eigen::Vector3d::Zero());
  // A damaged origin comment is refused, naming its line.
  std::string bytes = test::readFileBytes(path("m.bt"));
  bytes.replace(bytes.find("map_origin"), 10, "map_orygin");
  test::writeFileBytes(path("bad.bt"), bytes);
  EXPECT_THROW(io::readBt(path("bad.bt"), options()), FileError);
}
