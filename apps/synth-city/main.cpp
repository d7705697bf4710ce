// synth-city: a deterministic synthetic city scanned by a car-mounted 64-beam LiDAR, written as a
// KITTI odometry sequence (velodyne/NNNNNN.bin, times.txt, calib.txt, poses/SS.txt), so that
// map-build's tests and benchmarks run the real input path at any length. Same options, same bytes.
#include "City.h"
#include "Lidar.h"

#include <rangemap/core/Pose3D.h>
#include <rangemap/files/AtomicFile.h>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <span>
#include <string>

namespace {

namespace fs = std::filesystem;
using rangemap::Pose3D;
using namespace rangemap::synth;

void writeText(const fs::path& path, const std::string& text) {
  rangemap::writeFileAtomically(path.string(), std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

/// KITTI's Velodyne-to-cam0 rotation (x forward, y left, z up to x right, y down, z forward).
Pose3D veloToCam0() {
  Eigen::Matrix3d R;
  R << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  return Pose3D(Eigen::Vector3d(0.0, -0.08, -0.27), R);
}

std::string poseLine(const Pose3D& p) {
  std::string line;
  char v[32];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      std::snprintf(v, sizeof v, "%.12e", c < 3 ? p.rotation()(r, c) : p.translation()[r]);
      line += (line.empty() ? "" : " ") + std::string(v);
    }
  }
  return line + "\n";
}

/// The car's pose as the Velodyne's in the world (the city's frame), and as KITTI's cam0 pose
/// relative to the first scan's cam0.
Pose3D lidarInWorld(const CarPose& p, double height) {
  return Pose3D(p.x, p.y, height, p.yaw, 0.0, 0.0);
}

void writeSequence(const fs::path& out, const std::string& sequence, const City& city, const std::vector<CarPose>& drive,
                   const LidarOptions& lidar, std::uint64_t seed) {
  const fs::path dir = out / "sequences" / sequence;
  fs::create_directories(dir / "velodyne");
  fs::create_directories(out / "poses");
  std::string times, poses;
  const Pose3D tr = veloToCam0(), tr_inv = tr.inverse();
  const Pose3D first_inv = lidarInWorld(drive.front(), lidar.height).inverse();
  for (std::size_t i = 0; i < drive.size(); ++i) {
    const std::vector<float> points = scanCity(city, drive[i], lidar, seed);
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.bin", i);
    rangemap::writeFileAtomically((dir / "velodyne" / name).string(),
                                  std::span(reinterpret_cast<const std::uint8_t*>(points.data()), points.size() * sizeof(float)));
    char t[32];
    std::snprintf(t, sizeof t, "%e\n", 0.1 * double(i));
    times += t;
    poses += poseLine(tr + (first_inv + lidarInWorld(drive[i], lidar.height)) + tr_inv);
  }
  writeText(dir / "times.txt", times);
  writeText(out / "poses" / (sequence + ".txt"), poses);
  std::string calib;
  for (int k = 0; k < 4; ++k) calib += "P" + std::to_string(k) + ": 7.188560000000e+02 0 6.071928000000e+02 0 0 7.188560000000e+02 1.852157000000e+02 0 0 0 1 0\n";
  std::string tr_line = poseLine(tr);
  calib += "Tr: " + tr_line;
  writeText(dir / "calib.txt", calib);
}

}  // namespace

int main(int argc, char** argv) {
  CityOptions city;
  LidarOptions lidar;
  std::string out, sequence = "00";
  int scans = 10;
  double speed = 10.0, rate = 10.0, lane = 2.5;
  CLI::App app{"synth-city: a synthetic city (streets, buildings, trees, parked cars) scanned by a car-mounted 64-beam LiDAR,\n"
               "written as a KITTI odometry sequence: OUT/sequences/SS/{velodyne/NNNNNN.bin,times.txt,calib.txt} and OUT/poses/SS.txt.\n"
               "The same options give the same bytes."};
  app.add_option("out", out, "the folder to write (KITTI's dataset root)")->required();
  app.add_option("--scans", scans, "scans to write")->check(CLI::Range(1, 10000000));
  app.add_option("--seed", city.seed, "the city's and the drive's seed");
  app.add_option("--blocks", city.blocks_x, "blocks along x and y")->check(CLI::Range(1, 1000));
  app.add_option("--block-size", city.block_size, "block edge, metres")->check(CLI::Range(20.0, 1000.0));
  app.add_option("--street-width", city.street_width, "street width, metres")->check(CLI::Range(8.0, 100.0));
  app.add_option("--beams", lidar.beams, "LiDAR beams")->check(CLI::Range(1, 256));
  app.add_option("--azimuth-steps", lidar.azimuth_steps, "rays per beam and turn")->check(CLI::Range(8, 8192));
  app.add_option("--max-range", lidar.max_range, "LiDAR range, metres")->check(CLI::Range(1.0, 1000.0));
  app.add_option("--speed", speed, "driving speed, m/s")->check(CLI::Range(0.0, 60.0));
  app.add_option("--rate", rate, "scans per second")->check(CLI::Range(0.1, 100.0));
  app.add_option("--sequence", sequence, "the sequence's name (two digits in KITTI)");
  CLI11_PARSE(app, argc, argv);
  city.blocks_y = city.blocks_x;
  try {
    const City c = makeCity(city);
    const std::vector<CarPose> drive = driveStreets(c, scans, speed, rate, lane, city.seed);
    writeSequence(out, sequence, c, drive, lidar, city.seed);
    std::fprintf(stderr, "synth-city: %d scans of a %dx%d-block city (%zu buildings and cars, %zu trees) -> %s\n", scans, city.blocks_x,
                 city.blocks_y, c.boxes.size(), c.trees.size(), out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "synth-city: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
