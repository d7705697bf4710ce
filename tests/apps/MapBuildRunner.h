#pragma once

// Running the built map-build binary from end-to-end tests, and reading what it wrote.
#include <TestData.h>

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace rangemap::test {

struct Result {
  int code;
  std::string err;
};

/// Runs map-build with the arguments; returns its exit code and standard error.
inline Result mapBuild(const std::vector<std::string>& args) {
  std::string cmd = std::string("'") + MAP_BUILD + "'";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " 2>&1 >/dev/null";
  FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out};
}

inline std::string shippedTum() { return projectData("tum_rgbd_fr1_rpy_10").string(); }

inline std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

inline std::vector<Eigen::Vector3d> loadPcd(const std::string& path) {
  pcl::PointCloud<pcl::PointXYZ> pc;
  EXPECT_EQ(pcl::io::loadPCDFile(path, pc), 0) << path;
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : pc) out.emplace_back(p.x, p.y, p.z);
  return out;
}

}  // namespace rangemap::test
