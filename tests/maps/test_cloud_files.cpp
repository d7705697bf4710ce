// Reading .pcd and .ply back: what the writers wrote, what PCL writes and reads, and damaged files
// as FileErrors naming file and offset.
#include <DataPaths.h>
#include <TestData.h>

#include <rangemap/files/FileError.h>
#include <rangemap/maps/VoxelCloud.h>
#include <rangemap/maps/io/PcdFile.h>
#include <rangemap/maps/io/PlyFile.h>

#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <filesystem>
#include <fstream>
#include <random>

using namespace rangemap;
namespace fs = std::filesystem;

namespace {

MapCloud randomCloud(std::size_t n, bool colour, const Eigen::Vector3d& origin) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-20.f, 20.f);
  MapCloud c;
  c.origin = origin;
  for (std::size_t i = 0; i < n; ++i) {
    c.points.emplace_back(u(rng), u(rng), u(rng));
    if (colour) c.colours.push_back({std::uint8_t(rng()), std::uint8_t(rng()), std::uint8_t(rng())});
  }
  return c;
}

void expectSameWorldPoints(const MapCloud& read, const MapCloud& written, double tolerance) {
  ASSERT_EQ(read.points.size(), written.points.size());
  ASSERT_EQ(read.colours.size(), written.colours.size());
  for (std::size_t i = 0; i < written.points.size(); ++i) {
    if (tolerance == 0) {
      ASSERT_EQ(read.worldPoint(i), written.worldPoint(i)) << i;
    } else {
      ASSERT_LE((read.worldPointInDouble(i) - written.worldPointInDouble(i)).norm(), tolerance) << i;
    }
    if (!written.colours.empty()) {
      ASSERT_EQ(read.colours[i], written.colours[i]) << i;
    }
  }
}

TEST(CloudFiles, PcdRoundTripsInEveryEncoding) {
  const test::TempDir dir;
  const fs::path path = (dir.path() / "cloud.pcd");
  for (const auto encoding : {io::PcdEncoding::ascii, io::PcdEncoding::binary, io::PcdEncoding::binary_compressed}) {
    for (const bool colour : {false, true}) {
      const MapCloud local = randomCloud(3000, colour, Eigen::Vector3d(1, 2, 3));
      io::writePcd(local, path.string(), encoding);
      expectSameWorldPoints(io::readPcd(path.string()), local, 0);
      // UTM-sized coordinates: float64 in the file, a map origin on reading, millimetres kept.
      const MapCloud utm = randomCloud(3000, colour, Eigen::Vector3d(500000.25, 4'100'000.5, 30));
      io::writePcd(utm, path.string(), encoding);
      const MapCloud back = io::readPcd(path.string());
      EXPECT_GT(back.origin.norm(), 1e5);
      expectSameWorldPoints(back, utm, 1e-3);
    }
  }
}

TEST(CloudFiles, PcdReadsWhatPclWritesAsPclReadsIt) {
  const test::TempDir dir;
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-5.f, 5.f);
  for (int i = 0; i < 1000; ++i) {
    pcl::PointXYZRGB p{std::uint8_t(rng()), std::uint8_t(rng()), std::uint8_t(rng())};
    p.x = u(rng), p.y = u(rng), p.z = u(rng);
    cloud.push_back(p);
  }
  const fs::path path = (dir.path() / "pcl.pcd");
  for (int encoding = 0; encoding < 3; ++encoding) {
    if (encoding == 0) pcl::io::savePCDFileASCII(path.string(), cloud);
    if (encoding == 1) pcl::io::savePCDFileBinary(path.string(), cloud);
    if (encoding == 2) pcl::io::savePCDFileBinaryCompressed(path.string(), cloud);
    // PCL's ASCII keeps 8 digits: the reference is what PCL itself reads back.
    pcl::PointCloud<pcl::PointXYZRGB> reference;
    ASSERT_EQ(pcl::io::loadPCDFile(path.string(), reference), 0);
    const MapCloud read = io::readPcd(path.string());
    ASSERT_EQ(read.points.size(), reference.size()) << encoding;
    for (std::size_t i = 0; i < reference.size(); ++i) {
      ASSERT_EQ(read.worldPoint(i), Eigen::Vector3f(reference[i].x, reference[i].y, reference[i].z)) << encoding << " " << i;
      ASSERT_EQ(read.colours[i], (RGB8{reference[i].r, reference[i].g, reference[i].b})) << encoding << " " << i;
    }
  }
}

TEST(CloudFiles, PcdOfRecordedLidarScansEqualsPclsReading) {
  const fs::path folder = test::sharedData("lidar_pcd_pair_fast_gicp");
  if (!fs::is_directory(folder)) GTEST_SKIP() << "shared LiDAR PCDs not found at " << folder;
  for (const char* name : {"251370668.pcd", "251371071.pcd"}) {
    pcl::PointCloud<pcl::PointXYZ> reference;
    ASSERT_EQ(pcl::io::loadPCDFile((folder / name).string(), reference), 0);
    const MapCloud read = io::readPcd((folder / name).string());
    ASSERT_EQ(read.points.size(), reference.size()) << name;
    for (std::size_t i = 0; i < reference.size(); ++i) {
      const Eigen::Vector3f p = read.worldPoint(i), q(reference[i].x, reference[i].y, reference[i].z);
      ASSERT_TRUE(p == q || (p.hasNaN() && q.hasNaN())) << name << " " << i;
    }
  }
}

TEST(CloudFiles, DamagedPcdsAreFileErrors) {
  const test::TempDir dir;
  const fs::path good = (dir.path() / "good.pcd"), bad = (dir.path() / "bad.pcd");
  for (const auto encoding : {io::PcdEncoding::ascii, io::PcdEncoding::binary, io::PcdEncoding::binary_compressed}) {
    io::writePcd(randomCloud(500, true, Eigen::Vector3d::Zero()), good.string(), encoding);
    const std::string bytes = test::readFileBytes(good);
    for (std::size_t cut = 0; cut + 1 < bytes.size(); cut += bytes.size() / 53 + 1) {
      test::writeFileBytes(bad, bytes.substr(0, cut));
      EXPECT_THROW(io::readPcd(bad.string()), FileError) << int(encoding) << " cut at " << cut;
    }
  }
  const std::string header = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  // A compressed cloud claiming 12 GB of points in a few bytes: refused before any allocation.
  std::string huge = header + "WIDTH 1000000000\nHEIGHT 1\nPOINTS 1000000000\nDATA binary_compressed\n";
  const std::uint32_t sizes[2] = {16, 3'000'000'000u};
  huge.append(reinterpret_cast<const char*>(sizes), 8).append(16, '\0');
  for (const std::string& text : {huge, header + "WIDTH 4\nHEIGHT 1\nPOINTS 5\nDATA ascii\n1 2 3\n",
                                  header + "WIDTH 9999999999\nHEIGHT 9999999999\nPOINTS 1\nDATA binary\n",
                                  std::string("FIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2\n"),
                                  header + "WIDTH 1\nPOINTS 1\nDATA ascii\n1 2 zebra\n"}) {
    test::writeFileBytes(bad, text);
    try {
      io::readPcd(bad.string());
      ADD_FAILURE() << "accepted: " << text.substr(0, 80);
    } catch (const FileError& e) {
      EXPECT_EQ(e.path(), bad.string());
    }
  }
}

// VIEWPOINT is PCL's sensor_origin_ and sensor_orientation_ (w first); the identity without one.
TEST(CloudFiles, PcdViewpointIsPclsSensorPose) {
  const test::TempDir dir;
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.push_back(pcl::PointXYZ(1, 2, 3));
  cloud.sensor_origin_ = Eigen::Vector4f(1.5f, -2.25f, 0.75f, 0);
  cloud.sensor_orientation_ = Eigen::Quaternionf(Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized()));
  const std::string path = (dir.path() / "v.pcd").string();
  ASSERT_EQ(pcl::io::savePCDFileBinary(path, cloud), 0);
  Pose3D read;
  EXPECT_EQ(io::readPcd(path, &read).points.size(), 1u);
  const Pose3D header_only = io::readPcdViewpoint(path);
  EXPECT_EQ(header_only.rotation(), read.rotation());
  EXPECT_EQ(header_only.translation(), read.translation());
  EXPECT_TRUE(read.translation().isApprox(Eigen::Vector3d(1.5, -2.25, 0.75)));
  EXPECT_TRUE(read.rotation().isApprox(cloud.sensor_orientation_.toRotationMatrix().cast<double>(), 1e-5));
  io::writePcd(randomCloud(5, false, Eigen::Vector3d::Zero()), path);  // PCL's default VIEWPOINT
  EXPECT_TRUE(io::readPcdViewpoint(path).rotation().isIdentity());
  const std::string header = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n";
  for (const char* viewpoint : {"VIEWPOINT 0 0 0 1 0 0\n", "VIEWPOINT 0 0 0 1.5 0 0 0\n", "VIEWPOINT 0 nan 0 1 0 0 0\n", "VIEWPOINT 0 0 0 1 0 0 x\n"}) {
    test::writeFileBytes(path, header + viewpoint + "POINTS 1\nDATA ascii\n1 2 3\n");
    try {
      io::readPcdViewpoint(path);
      ADD_FAILURE() << "accepted: " << viewpoint;
    } catch (const FileError& e) {
      EXPECT_EQ(e.path(), path);
      EXPECT_NE(std::string(e.what()).find("VIEWPOINT"), std::string::npos) << e.what();
    }
    EXPECT_THROW(io::readPcd(path), FileError) << viewpoint;
  }
}

TEST(CloudFiles, PlyRoundTripsAndStepsOverFaces) {
  const test::TempDir dir;
  const fs::path path = (dir.path() / "cloud.ply");
  for (const auto encoding : {io::PlyEncoding::ascii, io::PlyEncoding::binary_little_endian}) {
    for (const bool colour : {false, true}) {
      const MapCloud c = randomCloud(2000, colour, Eigen::Vector3d(0.5, 0, 0));
      io::writePly(c, path.string(), encoding);
      expectSameWorldPoints(io::readPly(path.string()), c, 0);
      const MapCloud utm = randomCloud(2000, colour, Eigen::Vector3d(-600000.5, 5'000'000, 0));
      io::writePly(utm, path.string(), encoding);
      expectSameWorldPoints(io::readPly(path.string()), utm, 1e-3);
    }
  }
  // Big-endian, a face element before the vertices, float colours, a value out of range.
  std::string big = "ply\nformat binary_big_endian 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
                    "element vertex 2\nproperty double x\nproperty double y\nproperty double z\nproperty float red\n"
                    "property float green\nproperty uchar blue\nend_header\n";
  const auto be = [&](auto v) {
    char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    std::reverse(b, b + sizeof v);
    big.append(b, sizeof v);
  };
  big += char(3);
  be(std::int32_t(0)), be(std::int32_t(1)), be(std::int32_t(1));
  be(1.5), be(-2.0), be(3.25), be(1.0f), be(0.5f), big += char(7);
  be(4.0), be(5.0), be(6.0), be(2.0f), be(0.0f), big += char(255);
  test::writeFileBytes(path, big);
  const MapCloud read = io::readPly(path.string());
  ASSERT_EQ(read.points.size(), 2u);
  EXPECT_EQ(read.worldPointInDouble(0), Eigen::Vector3d(1.5, -2.0, 3.25));
  EXPECT_EQ(read.worldPointInDouble(1), Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(read.colours[0], (RGB8{255, 128, 7}));
  EXPECT_EQ(read.colours[1], (RGB8{255, 0, 255}));
}

TEST(CloudFiles, DamagedPlysAreFileErrors) {
  const test::TempDir dir;
  const fs::path good = (dir.path() / "good.ply"), bad = (dir.path() / "bad.ply");
  for (const auto encoding : {io::PlyEncoding::ascii, io::PlyEncoding::binary_little_endian}) {
    io::writePly(randomCloud(300, true, Eigen::Vector3d::Zero()), good.string(), encoding);
    const std::string bytes = test::readFileBytes(good);
    for (std::size_t cut = 0; cut + 1 < bytes.size(); cut += bytes.size() / 41 + 1) {
      test::writeFileBytes(bad, bytes.substr(0, cut));
      EXPECT_THROW(io::readPly(bad.string()), FileError) << "cut at " << cut;
    }
  }
  for (const std::string& text : {std::string("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n"),
                                  std::string("ply\nformat binary_little_endian 1.0\nelement empty 99999999999\n"
                                              "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n"),
                                  std::string("ply\nformat ascii 1.0\nelement vertex 100000000000\nproperty float x\n"
                                              "property float y\nproperty float z\nend_header\n1 2 3\n"),
                                  std::string("not a ply\n")}) {
    test::writeFileBytes(bad, text);
    EXPECT_THROW(io::readPly(bad.string()), FileError) << text;
  }
}

TEST(CloudFiles, MapCloudOfWorldPointsKeepsFloatsExactly) {
  const std::vector<Eigen::Vector3d> near{{0.1, 0.2, 0.3}, {-8000, 8000, 1}};
  const MapCloud c = mapCloudOfWorldPoints(near);
  EXPECT_EQ(c.origin, Eigen::Vector3d::Zero());
  EXPECT_EQ(c.worldPoint(0), Eigen::Vector3f(0.1f, 0.2f, 0.3f));
  const MapCloud far = mapCloudOfWorldPoints({{500000.123, 4100000.456, 10.0}, {500001.0, 4100001.0, 11.0}});
  EXPECT_EQ(far.origin, Eigen::Vector3d(500000, 4100000, 10));
  EXPECT_NEAR((far.worldPointInDouble(0) - Eigen::Vector3d(500000.123, 4100000.456, 10.0)).norm(), 0, 1e-6);
}

}  // namespace
