#include <SyntheticScenes.h>
#include <TestData.h>
#include <TumFrames.h>
#include <rangemap/maps/VoxelCloud.h>
#include <rangemap/maps/io/OctreeFiles.h>
#include <rangemap/maps/io/PcdFile.h>
#include <rangemap/maps/io/PlyFile.h>
#include <rangemap/maps/io/PreviewPng.h>
#include <rangemap/files/FileError.h>

#include <gtest/gtest.h>
#include <octomap/AbstractOcTree.h>
#include <opencv2/imgcodecs.hpp>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <type_traits>
#include <memory>

using namespace rangemap;
using rangemap::test::TempDir;

namespace {

OccupancyOptions exportOptions(double res) {
  OccupancyOptions o;
  o.resolution = res;
  return o;
}

Scan room() { return test::roomScan({0.1f, 0.2f, 1.3f}, 2.97f, 1.97f, 2.47f, 120, 40, 0.03f); }

std::string fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// The voxel map's own .bt and .ot writers against OctoMap's writers of the converted tree.
void expectBtAsOctoMapWritesIt(const VoxelMap& map, const TempDir& dir) {
  std::size_t skipped_bt = 0, skipped_ot = 0, skipped_by_conversion = 0;
  io::writeBt(map, dir.str("direct.bt"), &skipped_bt);
  io::writeOt(map, dir.str("direct.ot"), &skipped_ot);
  const OccupancyOctree tree = toOccupancyOctree(map, &skipped_by_conversion);
  io::writeBt(tree, dir.str("octomap.bt"));
  io::writeOt(tree, dir.str("octomap.ot"));
  EXPECT_EQ(skipped_bt, skipped_by_conversion);
  EXPECT_EQ(skipped_ot, skipped_by_conversion);
  for (const char* ext : {".bt", ".ot"}) {
    SCOPED_TRACE(ext);
    const std::string direct = fileBytes(dir.str(std::string("direct") + ext)), reference = fileBytes(dir.str(std::string("octomap") + ext));
    ASSERT_EQ(direct.size(), reference.size());
    EXPECT_TRUE(direct == reference) << "first difference at byte "
                                     << std::mismatch(direct.begin(), direct.end(), reference.begin()).first - direct.begin();
  }
}

/// Leaves of a .bt above the finest level, i.e. nodes pruned by OctoMap.
std::size_t prunedLeavesIn(const std::string& bt, double resolution) {
  octomap::OcTree tree(resolution);
  EXPECT_TRUE(tree.readBinary(bt));
  std::size_t n = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) n += it.getDepth() < tree.getTreeDepth();
  return n;
}

std::string firstLines(const std::string& path, int n) {
  std::ifstream in(path);
  std::string out, line;
  for (int i = 0; i < n && std::getline(in, line); ++i) out += line + "\n";
  return out;
}

}  // namespace

TEST(Exports, BtAndOtAreReadBackByOctoMap) {
  TempDir dir;
  OccupancyOctree map({exportOptions(0.1)});
  map.insertScan(room());
  io::writeBt(map, dir.str("m.bt"));
  io::writeOt(map, dir.str("m.ot"));

  octomap::OcTree bt(0.1);
  ASSERT_TRUE(bt.readBinary(dir.str("m.bt")));
  EXPECT_DOUBLE_EQ(bt.getResolution(), 0.1);
  std::size_t checked = 0;
  for (auto it = map.octree().begin_leafs(), end = map.octree().end_leafs(); it != end; ++it, ++checked) {
    const octomap::OcTreeNode* n = bt.search(it.getKey());
    ASSERT_NE(n, nullptr);
    EXPECT_EQ(bt.isNodeOccupied(n), map.octree().isNodeOccupied(*it));
  }
  EXPECT_GT(checked, 1000u);

  std::unique_ptr<octomap::AbstractOcTree> ot(octomap::AbstractOcTree::read(dir.str("m.ot")));
  auto* tree = dynamic_cast<octomap::OcTree*>(ot.get());
  ASSERT_NE(tree, nullptr);
  EXPECT_EQ(tree->size(), map.octree().size());
  for (auto it = map.octree().begin_leafs(), end = map.octree().end_leafs(); it != end; ++it) {
    const octomap::OcTreeNode* n = tree->search(it.getKey());
    ASSERT_NE(n, nullptr);
    EXPECT_EQ(n->getLogOdds(), it->getLogOdds());
  }
}

TEST(Exports, ColourOctreeOtKeepsColours) {
  TempDir dir;
  ColourOctree map({exportOptions(0.1)});
  Scan scan = room();
  for (const auto& p : scan.points) scan.colours.push_back(RGB8{std::uint8_t(p.z() * 80), 10, 200});
  map.insertScan(scan);
  io::writeOt(map, dir.str("c.ot"));
  std::unique_ptr<octomap::AbstractOcTree> ot(octomap::AbstractOcTree::read(dir.str("c.ot")));
  auto* tree = dynamic_cast<octomap::ColorOcTree*>(ot.get());
  ASSERT_NE(tree, nullptr) << "read back as " << (ot ? ot->getTreeType() : "nothing");
  std::size_t coloured = 0;
  for (auto it = map.octree().begin_leafs(), end = map.octree().end_leafs(); it != end; ++it) {
    const auto* n = tree->search(it.getKey());
    ASSERT_NE(n, nullptr);
    EXPECT_EQ(n->getColor(), it->getColor());
    coloured += it->isColorSet();
  }
  EXPECT_GT(coloured, 500u);
}

TEST(Exports, PcdInEveryEncodingIsReadBackByPcl) {
  TempDir dir;
  MapCloud cloud;
  cloud.origin = Eigen::Vector3d(100.0, -20.0, 3.0);
  for (int i = 0; i < 500; ++i) {
    cloud.points.emplace_back(0.001f * float(i) + 0.1f / 3.0f, std::sin(float(i)), 1.0f / float(i + 1));
    cloud.colours.push_back(RGB8{std::uint8_t(i), std::uint8_t(255 - i % 256), 7});
  }
  for (auto enc : {io::PcdEncoding::ascii, io::PcdEncoding::binary, io::PcdEncoding::binary_compressed}) {
    const std::string path = dir.str("c" + std::to_string(int(enc)) + ".pcd");
    io::writePcd(cloud, path, enc);
    pcl::PointCloud<pcl::PointXYZRGB> back;
    ASSERT_EQ(pcl::io::loadPCDFile(path, back), 0);
    ASSERT_EQ(back.size(), cloud.points.size());
    for (std::size_t i = 0; i < back.size(); ++i) {
      const Eigen::Vector3f w = (cloud.points[i].cast<double>() + cloud.origin).cast<float>();
      EXPECT_EQ(back[i].x, w.x());  // exact, ASCII included (round-trip precision)
      EXPECT_EQ(back[i].y, w.y());
      EXPECT_EQ(back[i].z, w.z());
      EXPECT_EQ(back[i].r, cloud.colours[i].r);
      EXPECT_EQ(back[i].g, cloud.colours[i].g);
    }
    EXPECT_NE(firstLines(path, 11).find("VIEWPOINT 0 0 0 1 0 0 0\n"), std::string::npos);
  }
}

namespace {

/// The same cloud written by PCL's own PCDWriter, in world coordinates rounded to float.
template <class PointT>
std::string pclWritten(const MapCloud& cloud, io::PcdEncoding enc, const std::string& path) {
  pcl::PointCloud<PointT> pc;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    PointT p;
    const Eigen::Vector3f w = (cloud.points[i].cast<double>() + cloud.origin).cast<float>();
    p.x = w.x(), p.y = w.y(), p.z = w.z();
    if constexpr (std::is_same_v<PointT, pcl::PointXYZRGB>) p.r = cloud.colours[i].r, p.g = cloud.colours[i].g, p.b = cloud.colours[i].b;
    pc.push_back(p);
  }
  pcl::PCDWriter writer;
  if (enc == io::PcdEncoding::ascii) writer.writeASCII(path, pc, std::numeric_limits<float>::max_digits10);
  if (enc == io::PcdEncoding::binary) writer.writeBinary(path, pc);
  return fileBytes(path);
}

}  // namespace

TEST(Exports, PcdAsciiAndBinaryAreByteForBytePclsOwn) {
  TempDir dir;
  MapCloud cloud;
  cloud.origin = Eigen::Vector3d(100.0, -20.0, 3.0);
  for (int i = 0; i < 300; ++i) {
    // Values of every magnitude a float keeps to the millimetre (below 8192 m; beyond that the
    // coordinates are written as float64): exponents, negative zero, integers, long fractions.
    const float t = float(i);
    cloud.points.emplace_back(std::pow(10.0f, t / 26.0f - 8.0f) - 100.0f, std::sin(t) * 1e-3f + 20.0f, i % 7 == 0 ? -3.0f : 1.0f / (t + 1));
    cloud.colours.push_back(RGB8{std::uint8_t(i), std::uint8_t(255 - i % 256), std::uint8_t(i * 7)});
  }
  for (bool colour : {false, true}) {
    MapCloud c = cloud;
    if (!colour) c.colours.clear();
    for (auto enc : {io::PcdEncoding::ascii, io::PcdEncoding::binary}) {
      const std::string ours = dir.str("ours.pcd"), theirs = dir.str("pcl.pcd");
      io::writePcd(c, ours, enc);
      const std::string expected = colour ? pclWritten<pcl::PointXYZRGB>(c, enc, theirs) : pclWritten<pcl::PointXYZ>(c, enc, theirs);
      ASSERT_FALSE(expected.empty());
      EXPECT_EQ(fileBytes(ours), expected) << (colour ? "colour " : "") << (enc == io::PcdEncoding::ascii ? "ascii" : "binary");
    }
  }
}

TEST(Exports, PlyAsciiAndBinaryAreReadBackByPcl) {
  TempDir dir;
  MapCloud cloud;
  for (int i = 0; i < 100; ++i) {
    cloud.points.emplace_back(float(i) / 7.0f, -float(i), 0.5f);
    cloud.colours.push_back(RGB8{std::uint8_t(i), 1, 2});
  }
  for (auto enc : {io::PlyEncoding::ascii, io::PlyEncoding::binary_little_endian}) {
    const std::string path = dir.str(enc == io::PlyEncoding::ascii ? "a.ply" : "b.ply");
    io::writePly(cloud, path, enc);
    pcl::PointCloud<pcl::PointXYZRGB> back;
    pcl::PLYReader reader;
    ASSERT_EQ(reader.read(path, back), 0);
    ASSERT_EQ(back.size(), 100u);
    EXPECT_EQ(back[50].x, 50.0f / 7.0f);
    EXPECT_EQ(back[50].y, -50.0f);
    EXPECT_EQ(back[50].r, 50);
    EXPECT_EQ(back[50].b, 2);
  }
}

namespace {

/// Field `name` of point i of a PCL blob holding float64 coordinates.
double float64Field(const pcl::PCLPointCloud2& blob, std::size_t i, const std::string& name) {
  for (const auto& f : blob.fields) {
    if (f.name != name) continue;
    EXPECT_EQ(f.datatype, pcl::PCLPointField::FLOAT64) << name;
    double v;
    std::memcpy(&v, blob.data.data() + i * blob.point_step + f.offset, sizeof v);
    return v;
  }
  ADD_FAILURE() << "no field " << name;
  return 0;
}

}  // namespace

// A map at UTM-scale coordinates (x ≈ 4.5·10⁶ m, where a float's step is half a metre) keeps its
// millimetres in every .pcd and .ply encoding: the coordinates are written as float64, and PCL's
// readers find them so. A map near the origin keeps PCL's float32 layout.
TEST(Exports, UtmScaleCloudsKeepTheirMillimetres) {
  TempDir dir;
  MapCloud cloud;
  cloud.origin = Eigen::Vector3d(4512345.678, 5432109.876, 123.456);
  for (int i = 0; i < 200; ++i) cloud.points.emplace_back(0.0013f * float(i), -0.0021f * float(i), 0.5f + 0.0007f * float(i));
  cloud.colours.assign(cloud.points.size(), RGB8{10, 20, 30});
  ASSERT_TRUE(cloud.needsDoublePrecision());
  for (auto enc : {io::PcdEncoding::ascii, io::PcdEncoding::binary, io::PcdEncoding::binary_compressed}) {
    SCOPED_TRACE(int(enc));
    const std::string path = dir.str("utm" + std::to_string(int(enc)) + ".pcd");
    io::writePcd(cloud, path, enc);
    pcl::PCLPointCloud2 blob;
    ASSERT_EQ(pcl::io::loadPCDFile(path, blob), 0);
    ASSERT_EQ(std::size_t(blob.width) * blob.height, cloud.points.size());
    for (std::size_t i = 0; i < cloud.points.size(); i += 17) {
      const Eigen::Vector3d w = cloud.worldPointInDouble(i);
      EXPECT_NEAR(float64Field(blob, i, "x"), w.x(), 1e-6);
      EXPECT_NEAR(float64Field(blob, i, "y"), w.y(), 1e-6);
      EXPECT_NEAR(float64Field(blob, i, "z"), w.z(), 1e-6);
    }
  }
  for (auto enc : {io::PlyEncoding::ascii, io::PlyEncoding::binary_little_endian}) {
    SCOPED_TRACE(int(enc));
    const std::string path = dir.str(enc == io::PlyEncoding::ascii ? "utm_a.ply" : "utm_b.ply");
    io::writePly(cloud, path, enc);
    pcl::PCLPointCloud2 blob;
    pcl::PLYReader reader;
    ASSERT_EQ(reader.read(path, blob), 0);
    ASSERT_EQ(std::size_t(blob.width) * blob.height, cloud.points.size());
    for (std::size_t i = 0; i < cloud.points.size(); i += 17) {
      const Eigen::Vector3d w = cloud.worldPointInDouble(i);
      EXPECT_NEAR(float64Field(blob, i, "x"), w.x(), 1e-6);
      EXPECT_NEAR(float64Field(blob, i, "y"), w.y(), 1e-6);
    }
  }
  MapCloud local = cloud;
  local.origin = Eigen::Vector3d(100.0, -20.0, 3.0);
  EXPECT_FALSE(local.needsDoublePrecision());
  io::writePcd(local, dir.str("local.pcd"), io::PcdEncoding::ascii);
  std::ifstream in(dir.str("local.pcd"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("SIZE 4 4 4 4\n"), std::string::npos);
}

// The previews' drawing (OpenCV imgproc) is a module loaded on the first preview: linked, imgproc
// would be paid for at every process's start-up. Each check runs in a fresh process.
TEST(Exports, ThePreviewModuleLoadsOnTheFirstPreviewOnly) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        if (test::processHolds("librangemap_preview.so")) std::exit(1);
        TempDir dir;
        VoxelMap map({exportOptions(0.05)});
        map.insertScan(room());
        io::writeTopViewPng(occupiedVoxelCentres(map), 0.05, dir.str("top.png"));
        std::exit(test::processHolds("librangemap_preview.so") && !cv::imread(dir.str("top.png")).empty() ? 0 : 2);
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(Exports, APreviewModuleThatCannotLoadIsAFileErrorNamingThePng) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  TempDir dir;
  const std::string fake = dir.str("not-a-module.so");
  std::ofstream(fake) << "not a shared object\n";
  EXPECT_EXIT(
      {
        ::setenv("RANGEMAP_PREVIEW_MODULE", fake.c_str(), 1);
        VoxelMap map({exportOptions(0.05)});
        map.insertScan(room());
        try {
          io::writeSlicePng([&](const Eigen::Vector3d& p) { return map.stateAt(p); }, {-1, -1}, {1, 1}, 0.5, 0.05, dir.str("slice.png"));
        } catch (const FileError& e) {
          std::fprintf(stderr, "%s\n", e.what());
          std::exit(std::filesystem::exists(dir.str("slice.png")) ? 4 : 3);
        }
        std::exit(0);
      },
      ::testing::ExitedWithCode(3), "slice\\.png.*cannot load OpenCV imgproc's preview module .*not-a-module\\.so");
}

TEST(Exports, PngPreviewsShowTheMap) {
  TempDir dir;
  VoxelMap map({exportOptions(0.05)});
  map.insertScan(room());
  const MapCloud occupied = occupiedVoxelCentres(map);
  io::writeTopViewPng(occupied, 0.05, dir.str("top.png"));
  const cv::Mat top = cv::imread(dir.str("top.png"));
  ASSERT_FALSE(top.empty());
  // The room is 6 m × 4 m at 5 cm: 121 × 81 voxels, drawn 6 pixels each (800 / 121), plus margins.
  EXPECT_NEAR(top.cols, 6 * 121 + 80, 12);
  EXPECT_NEAR(top.rows, 6 * 81 + 80, 12);
  // The scale bar: black pixels in the bottom-left corner.
  EXPECT_EQ(top.at<cv::Vec3b>(top.rows - 20, 22), cv::Vec3b(0, 0, 0));
  io::writeSlicePng([&](const Eigen::Vector3d& p) { return map.stateAt(p); }, {-3.5, -2.5}, {3.5, 2.5}, 1.3, 0.05,
                    dir.str("slice.png"));
  const cv::Mat slice = cv::imread(dir.str("slice.png"));
  ASSERT_FALSE(slice.empty());
  // Centre of the room: free (white); outside the walls: unknown (grey); a wall: occupied.
  EXPECT_EQ(slice.at<cv::Vec3b>(40 + 50, 40 + 70), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(slice.at<cv::Vec3b>(40 + 2, 40 + 2), cv::Vec3b(160, 160, 160));
  // A slice through the floor voxels (floor at z = 0.03, voxels [0, 0.05)): mostly occupied.
  io::writeSlicePng([&](const Eigen::Vector3d& p) { return map.stateAt(p); }, {-3.5, -2.5}, {3.5, 2.5}, 0.025, 0.05,
                    dir.str("floor.png"));
  const cv::Mat floor = cv::imread(dir.str("floor.png"));
  int black = 0;
  for (int r = 40; r < floor.rows - 40; ++r)
    for (int c = 40; c < floor.cols - 40; ++c) black += floor.at<cv::Vec3b>(r, c) == cv::Vec3b(0, 0, 0);
  EXPECT_GT(black, 200);
}

TEST(Exports, VoxelMapConvertsToAnOctoMapTree) {
  VoxelMap voxels({exportOptions(0.1)});
  const Scan scan = room();
  voxels.insertScan(scan);
  voxels.insertScan(scan);
  const OccupancyOctree tree = toOccupancyOctree(voxels);
  std::size_t n = 0;
  voxels.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) {
    const Eigen::Vector3d c = voxels.centreOf(i);
    const auto p = tree.occupancyAt(c);
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(*p, probability(v.log_odds), 1e-6);
    ++n;
  });
  EXPECT_EQ(n, voxels.knownVoxelCount());
  EXPECT_EQ(occupiedVoxelCentres(tree).points.size(), occupiedVoxelCentres(voxels).points.size());
}

TEST(Exports, VoxelMapBtAndOtAreByteForByteOctoMapsOwn) {
  TempDir dir;
  // Real depth frames, inserted twice over: free space reaches the clamp and prunes.
  VoxelMap tum({exportOptions(0.05)});
  for (const Scan& scan : test::tumScans({.frames = 3, .stride = 2})) {
    tum.insertScan(scan);
    tum.insertScan(scan);
  }
  expectBtAsOctoMapWritesIt(tum, dir);
  EXPECT_GT(prunedLeavesIn(dir.str("direct.bt"), 0.05), 100u);

  // Finer, so that the blocks' subtrees are written in several chunks (of 256 blocks, in
  // parallel); the same map on one thread writes the same bytes.
  VoxelMap fine({exportOptions(0.02)}), one_thread({exportOptions(0.02), true, false, 1});
  for (const Scan& scan : test::tumScans({.frames = 3, .stride = 2})) {
    fine.insertScan(scan);
    one_thread.insertScan(scan);
  }
  ASSERT_GT(fine.blockCount(), 2 * 256u);
  expectBtAsOctoMapWritesIt(fine, dir);
  io::writeBt(one_thread, dir.str("one_thread.bt"));
  io::writeOt(one_thread, dir.str("one_thread.ot"));
  EXPECT_TRUE(fileBytes(dir.str("one_thread.bt")) == fileBytes(dir.str("direct.bt")));
  EXPECT_TRUE(fileBytes(dir.str("one_thread.ot")) == fileBytes(dir.str("direct.ot")));

  // A room swept until its whole inside is clamped free: nodes collapse several levels up.
  VoxelMap swept({exportOptions(0.1)});
  for (int i = 0; i < 6; ++i) swept.insertScan(room());
  expectBtAsOctoMapWritesIt(swept, dir);
  EXPECT_GT(prunedLeavesIn(dir.str("direct.bt"), 0.1), 100u);

  // Undiscretised end points and negative coordinates.
  VoxelMap exact({exportOptions(0.07), false});
  exact.insertScan(test::roomScan({-0.4f, -1.1f, 0.6f}, 2.2f, 1.5f, 2.0f, 90, 30, -0.8f));
  expectBtAsOctoMapWritesIt(exact, dir);

  expectBtAsOctoMapWritesIt(VoxelMap({exportOptions(0.05)}), dir);  // empty: a header and no nodes
}

TEST(Exports, VoxelMapBtLeavesOutVoxelsBeyondOctoMapKeys) {
  TempDir dir;
  // At 1 mm, OctoMap's 16-bit keys end 32.768 m from the origin; this scan crosses that edge.
  VoxelMap map({exportOptions(0.001)});
  Scan scan;
  scan.origin = Eigen::Vector3f(32.70f, 0.0f, 0.0f);
  for (int i = 0; i < 20; ++i) scan.points.emplace_back(32.80f, 0.001f * float(i), 0.0005f);
  map.insertScan(scan);
  expectBtAsOctoMapWritesIt(map, dir);
  std::size_t skipped = 0;
  io::writeBt(map, dir.str("edge.bt"), &skipped);
  EXPECT_GT(skipped, 0u);
}

TEST(Exports, FailuresLeaveExistingFilesAndNameThePath) {
  TempDir dir;
  const std::string path = dir.str("keep.pcd");
  std::ofstream(path) << "previous map";
  MapCloud empty;
  EXPECT_THROW(io::writePcd(empty, path), FileError);
  std::ifstream in(path);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), {}), "previous map");
  MapCloud one;
  one.points.emplace_back(1, 2, 3);
  try {
    io::writePly(one, dir.str("missing/dir/x.ply"));
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("missing/dir/x.ply"), std::string::npos);
  }
  EXPECT_THROW(io::writePcd(one, dir.str("missing/dir/x.pcd")), FileError);
}
