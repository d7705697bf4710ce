// map-build on a folder of point-cloud files: scans PCL writes with their VIEWPOINTs, or posed by
// a trajectory, give the tree OctoMap builds from the same points posed the same way; the files
// come in name order (digit runs as numbers) or by the times their names give.
#include "MapBuildRunner.h"

#include <OctoMapClouds.h>
#include <TestData.h>
#include <rangemap/core/Pose3D.h>
#include <rangemap/observation/io/Trajectory.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <fstream>
#include <random>
#include <sstream>

using namespace rangemap;
using namespace rangemap::test;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

/// A sensor-frame scan of a room-sized box around the sensor.
pcl::PointCloud<pcl::PointXYZ> roomCloud(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-4.0f, 4.0f);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (int i = 0; i < 1500; ++i) cloud.push_back(pcl::PointXYZ(u(rng), u(rng), u(rng) / 3));
  return cloud;
}

/// The VIEWPOINT line of a PCD file as map-build reads it (the numbers as doubles).
Pose3D viewpointOf(const std::string& path) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VIEWPOINT", 0) != 0) continue;
    std::istringstream s(line.substr(9));
    double v[7];
    for (double& x : v) s >> x;
    return Pose3D::FromQuaternion(v[0], v[1], v[2], v[3], v[4], v[5], v[6]);
  }
  return Pose3D();
}

/// Inserts a sensor-frame cloud posed by `pose` as map-build does: each point p composed as
/// pose ⊕ p in double and rounded to float once, from the pose's translation.
void insertPosed(octomap::OcTree& tree, const pcl::PointCloud<pcl::PointXYZ>& cloud, const Pose3D& pose) {
  octomap::Pointcloud world;
  for (const auto& p : cloud) {
    const Eigen::Vector3f w = pose.composePoint(Eigen::Vector3d(p.x, p.y, p.z)).cast<float>();
    world.push_back(w.x(), w.y(), w.z());
  }
  const Eigen::Vector3f o = pose.translation().cast<float>();
  tree.insertPointCloud(world, octomap::point3d(o.x(), o.y(), o.z()), -1, false, false);
}

std::string octreeBytes(const octomap::OcTree& tree) {
  std::ostringstream ot;
  tree.write(ot);
  return ot.str();
}

}  // namespace

// Scans with their sensor poses in their VIEWPOINTs, named so that only a numeric sort of the
// digit runs orders them: --octomap-exact gives OctoMap's tree of the same posed points.
TEST(MapBuild, CloudFolderPosedByViewpoints) {
  TempDir dir;
  fs::create_directories(dir.path() / "scans");
  const std::vector<std::string> names = {"scan_1.pcd", "scan_2.pcd", "scan_10.pcd"};  // the scan order
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> a(-3.1f, 3.1f);
  for (std::size_t i = 0; i < names.size(); ++i) {
    pcl::PointCloud<pcl::PointXYZ> cloud = roomCloud(unsigned(10 + i));
    cloud.sensor_origin_ = Eigen::Vector4f(0.4f * float(i), -0.3f, 0.2f * float(i), 0);
    cloud.sensor_orientation_ =
        Eigen::AngleAxisf(a(rng), Eigen::Vector3f::UnitZ()) * Eigen::AngleAxisf(a(rng) / 8, Eigen::Vector3f::UnitX());
    const std::string path = (dir.path() / "scans" / names[i]).string();
    ASSERT_EQ(i == 1 ? pcl::io::savePCDFileASCII(path, cloud) : pcl::io::savePCDFileBinary(path, cloud), 0);
  }
  std::ofstream(dir.path() / "scans" / "notes.txt") << "not a cloud\n";
  octomap::OcTree reference(0.1);
  for (const std::string& name : names) {
    const std::string path = (dir.path() / "scans" / name).string();
    pcl::PointCloud<pcl::PointXYZ> cloud;
    ASSERT_EQ(pcl::io::loadPCDFile(path, cloud), 0);
    EXPECT_FALSE(viewpointOf(path).rotation().isIdentity());
    insertPosed(reference, cloud, viewpointOf(path));
  }
  const auto r = mapBuild({dir.str("scans"), "--octomap-exact", "--resolution", "0.1", "-q", "-o", dir.str("m.ot")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(readAll(dir.str("m.ot")) == octreeBytes(reference));
  // Tiled: the one-process map.
  const auto tiled = mapBuild({dir.str("scans"), "--octomap-exact", "--resolution", "0.1", "-q", "-o", dir.str("t.ot"),
                               "--executor", "local", "--tile-depth", "9", "--groups", "2"});
  ASSERT_EQ(tiled.code, 0) << tiled.err;
  EXPECT_TRUE(readAll(dir.str("t.ot")) == octreeBytes(reference));
  // The order: a KITTI-format trajectory of the same poses, line i for the i-th file in name
  // order, gives the map only if scan_10 comes after scan_2.
  std::ofstream kitti(dir.str("kitti.txt"));
  kitti.precision(17);
  for (const std::string& name : names) {
    const Pose3D p = viewpointOf((dir.path() / "scans" / name).string());
    for (int row = 0; row < 3; ++row) {
      kitti << p.rotation()(row, 0) << ' ' << p.rotation()(row, 1) << ' ' << p.rotation()(row, 2) << ' '
            << p.translation()[row] << (row < 2 ? ' ' : '\n');
    }
  }
  kitti.close();
  const std::vector<double> index_times = {0, 1, 2};
  const io::Trajectory trajectory =
      io::Trajectory::load(dir.str("kitti.txt"), io::TrajectoryFormat::detect, &index_times);
  octomap::OcTree by_trajectory(0.1);
  for (std::size_t i = 0; i < names.size(); ++i) {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    ASSERT_EQ(pcl::io::loadPCDFile((dir.path() / "scans" / names[i]).string(), cloud), 0);
    insertPosed(by_trajectory, cloud, *trajectory.at(double(i), 0.1));
  }
  const auto posed = mapBuild({dir.str("scans"), "--poses", dir.str("kitti.txt"), "--octomap-exact", "--resolution",
                               "0.1", "-q", "-o", dir.str("k.ot")});
  ASSERT_EQ(posed.code, 0) << posed.err;
  EXPECT_TRUE(readAll(dir.str("k.ot")) == octreeBytes(by_trajectory));
  const auto info = mapBuildStdout({"--info", "--json", dir.str("scans")});
  EXPECT_EQ(info.code, 0);
  EXPECT_THAT(info.err, HasSubstr("\"points\": 4500"));
  EXPECT_THAT(info.err, HasSubstr("\"files_with_viewpoint\": 3"));
}

// --poses overrides the viewpoints: a KITTI-format file pose by pose in file order, a TUM-format
// one by the times the file names give; PLY scans (no viewpoint) take part like PCD ones.
TEST(MapBuild, CloudFolderPosedByATrajectory) {
  TempDir dir;
  fs::create_directories(dir.path() / "timed");
  const std::vector<std::string> stamps = {"100.5", "100.75", "101"};
  std::vector<pcl::PointCloud<pcl::PointXYZ>> clouds;
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    clouds.push_back(roomCloud(unsigned(20 + i)));
    const std::string base = (dir.path() / "timed" / stamps[i]).string();
    ASSERT_EQ(i == 2 ? pcl::io::savePLYFileBinary(base + ".ply", clouds[i])
                     : pcl::io::savePCDFileBinary(base + ".pcd", clouds[i]),
              0);
  }
  const std::vector<Pose3D> poses = {Pose3D(0.1, 0.2, 0.3, 0.5, 0.1, -0.2), Pose3D(-0.4, 0.6, 0.1, 1.9, 0, 0.05),
                                     Pose3D(1.1, -0.7, 0.2, -2.4, -0.1, 0)};
  std::ofstream kitti(dir.str("kitti.txt")), tum(dir.str("tum.txt"));
  kitti.precision(17), tum.precision(17);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Matrix3d& R = poses[i].rotation();
    const Eigen::Vector3d& t = poses[i].translation();
    for (int row = 0; row < 3; ++row)
      kitti << R(row, 0) << ' ' << R(row, 1) << ' ' << R(row, 2) << ' ' << t[row] << (row < 2 ? ' ' : '\n');
    const Eigen::Quaterniond q(R);
    tum << stamps[i] << ' ' << t.x() << ' ' << t.y() << ' ' << t.z() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z()
        << ' ' << q.w() << '\n';
  }
  kitti.close(), tum.close();
  const std::vector<double> times = {100.5, 100.75, 101};
  for (const char* file : {"kitti.txt", "tum.txt"}) {
    const io::Trajectory trajectory = io::Trajectory::load(dir.str(file), io::TrajectoryFormat::detect, &times);
    octomap::OcTree reference(0.1);
    for (std::size_t i = 0; i < clouds.size(); ++i) insertPosed(reference, clouds[i], *trajectory.at(times[i], 0.1));
    const auto r = mapBuild({dir.str("timed"), "--poses", dir.str(file), "--octomap-exact", "--resolution", "0.1", "-q",
                             "-o", dir.str("m.ot")});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(readAll(dir.str("m.ot")) == octreeBytes(reference)) << file;
  }
}

TEST(MapBuild, CloudFolderErrorsNameTheFile) {
  TempDir dir;
  fs::create_directories(dir.path() / "bad");
  ASSERT_EQ(pcl::io::savePCDFileBinary(dir.str("bad/0.pcd"), roomCloud(1)), 0);
  std::ofstream(dir.str("bad/1.pcd"))
      << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
         "VIEWPOINT 0 0 0 2 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n";
  const auto r = mapBuild({dir.str("bad"), "-o", dir.str("m.bt")});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("1.pcd"));
  EXPECT_THAT(r.err, HasSubstr("VIEWPOINT"));
  EXPECT_FALSE(fs::exists(dir.str("m.bt")));
  fs::create_directories(dir.path() / "empty");
  const auto e = mapBuild({dir.str("empty"), "--format", "clouds", "-o", dir.str("e.bt")});
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("no .pcd or .ply files"));
}
