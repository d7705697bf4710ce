#pragma once

// Running the built map-build binary from end-to-end tests, and reading what it wrote.
#include <TestData.h>

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace rangemap::test {

struct Result {
  int code;
  std::string err;
};

/// A shell command's exit code and what it printed on the stream it was asked for.
inline Result runCommand(const std::string& cmd) {
  FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out};
}

inline std::string mapBuildCommand(const std::vector<std::string>& args) {
  std::string cmd = std::string("'") + MAP_BUILD + "'";
  for (const auto& a : args) cmd += " '" + a + "'";
  return cmd;
}

/// Runs map-build with the arguments; returns its exit code and standard error.
inline Result mapBuild(const std::vector<std::string>& args) { return runCommand(mapBuildCommand(args) + " 2>&1 >/dev/null"); }

/// Runs map-build with the arguments; returns its exit code and standard output (in `err`).
inline Result mapBuildStdout(const std::vector<std::string>& args) { return runCommand(mapBuildCommand(args) + " 2>/dev/null"); }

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

/// A TUM folder of `frames` frames, all the same shipped depth image at a fixed pose: a run over
/// it takes as long as needed, whatever the machine's speed.
inline std::string longTumFolder(const TempDir& dir, int frames) {
  const std::filesystem::path folder = dir.path() / "rgbd_dataset_freiburg1_long";
  std::filesystem::create_directories(folder / "depth");
  const std::filesystem::path shipped = shippedTum();
  std::string first;
  {
    std::ifstream in(shipped / "depth.txt");
    for (std::string line; std::getline(in, line);) {
      if (!line.empty() && line[0] != '#') {
        first = line.substr(line.find(' ') + 1);
        break;
      }
    }
  }
  std::filesystem::copy_file(shipped / first, folder / "depth" / "frame.png");
  std::ofstream depth(folder / "depth.txt"), truth(folder / "groundtruth.txt");
  for (int i = 0; i < frames; ++i) {
    const double t = 1000.0 + 0.01 * i;
    depth << std::fixed << t << " depth/frame.png\n";
    truth << std::fixed << t << " 1.3 0.6 1.5 0.66 0.65 -0.29 -0.23\n";
  }
  return folder.string();
}

struct Interrupted {
  bool exited;  ///< ended by exit(), not killed
  int code;     ///< its exit code when it exited
};

/// Starts map-build with the arguments, sends it `signal` after `after_ms` milliseconds (or, when
/// `wait_for` is given, once its standard error, sent to `stderr_path`, holds that text; at most
/// 10 minutes, however slow the build) and waits for it to end.
inline Interrupted interruptedMapBuild(const std::vector<std::string>& args, int signal, int after_ms,
                                       const std::string& stderr_path = "", const std::string& wait_for = "") {
  std::vector<char*> argv{const_cast<char*>(MAP_BUILD)};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!stderr_path.empty()) std::freopen(stderr_path.c_str(), "w", stderr);
    ::execv(MAP_BUILD, argv.data());
    ::_exit(127);
  }
  ::usleep(useconds_t(after_ms) * 1000);
  for (int waited = 0; !wait_for.empty() && waited < 6000; ++waited) {
    if (readAll(stderr_path).find(wait_for) != std::string::npos) break;
    ::usleep(100 * 1000);
  }
  ::kill(pid, signal);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return {WIFEXITED(status), WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

}  // namespace rangemap::test
