// How a SLAM system uses rangemap, played on the shipped TUM RGB-D frames:
//   - the mapping thread inserts each frame as it arrives, at its ground-truth pose;
//   - a planner thread queries the growing map all the while (castRay fans from the camera), each
//     query seeing the map between two whole frames;
//   - halfway the map is saved to .vdb (from a view, while the planner keeps going), the system
//     "restarts", loads it and maps on;
//   - the resumed map is checked against the map of one uninterrupted run, and the last camera's
//     view is rendered from the map (the depth image frame-to-model tracking compares with).
// Usage: live_mapping TUM_FOLDER OUTPUT_FOLDER
#include <rangemap/integration/InsertObservation.h>
#include <rangemap/integration/LiveMap.h>
#include <rangemap/maps/RenderDepth.h>
#include <rangemap/maps/io/VdbFile.h>
#include <rangemap/observation/io/TumRgbdFolder.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

using namespace rangemap;

namespace {

struct Frame {
  std::shared_ptr<Observation3DRangeScan> observation;
  Pose3D robot_pose;
};

std::vector<Frame> framesOf(const io::TumRgbdFolder& tum) {
  const std::optional<io::Trajectory> truth = tum.groundTruth();
  std::vector<Frame> frames;
  for (std::size_t i = 0; truth && i < tum.size(); ++i) {
    if (const auto pose = truth->at(tum.timestamp(i), 0.1)) frames.push_back({tum.load(i), *pose});
  }
  return frames;
}

VoxelMapOptions mapOptions() {
  VoxelMapOptions o;
  o.occupancy.resolution = 0.05;
  return o;
}

/// The planner: casts a fan of rays from the newest camera position into each view it takes,
/// until stopped. Views never go back in time.
class Planner {
 public:
  explicit Planner(const LiveMap<VoxelMap>& map) : thread_([this, &map] { run(map); }) {}
  ~Planner() { stop(); }
  void setCamera(const Eigen::Vector3d& p) { camera_x_ = p.x(), camera_y_ = p.y(), camera_z_ = p.z(); }
  void stop() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }
  std::size_t queries() const { return queries_; }
  bool wentBack() const { return went_back_; }

 private:
  void run(const LiveMap<VoxelMap>& map) {
    std::uint64_t newest = 0;
    while (running_) {
      const LiveMap<VoxelMap>::View view = map.read();
      went_back_ = went_back_ || view.updates() < newest;
      newest = view.updates();
      const Eigen::Vector3d camera(camera_x_, camera_y_, camera_z_);
      for (int k = 0; k < 16; ++k) {
        const double a = k * 2 * M_PI / 16;
        (void)view->castRay(camera, Eigen::Vector3d(std::cos(a), std::sin(a), -0.2), 4.0);
      }
      ++queries_;
    }
  }

  std::atomic<bool> running_{true}, went_back_{false};
  std::atomic<double> camera_x_{0}, camera_y_{0}, camera_z_{0};
  std::atomic<std::size_t> queries_{0};
  std::thread thread_;
};

/// Frames [first, last) into the live map, the planner querying meanwhile.
void mapFrames(LiveMap<VoxelMap>& live, const std::vector<Frame>& frames, std::size_t first, std::size_t last, Planner& planner) {
  for (std::size_t i = first; i < last; ++i) {
    insertObservationInto(live, *frames[i].observation, &frames[i].robot_pose);
    planner.setCamera((frames[i].robot_pose + frames[i].observation->sensorPose).translation());
  }
}

std::string bytesOf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// The share of the frame's valid pixels whose rendered depth lies within 10 cm of the measured.
double renderedAgreement(const VoxelMap& map, const Frame& frame) {
  const Observation3DRangeScan& obs = *frame.observation;
  const DepthImage rendered = renderDepth(map, obs.cameraParams, frame.robot_pose + obs.sensorPose);
  std::size_t valid = 0, close = 0;
  for (Eigen::Index r = 0; r < rendered.rows(); ++r) {
    for (Eigen::Index c = 0; c < rendered.cols(); ++c) {
      const float measured = obs.rangeImage(r, c);
      if (!(measured > 0)) continue;
      ++valid;
      close += std::abs(rendered(r, c) - measured) < 0.1f;
    }
  }
  return valid ? double(close) / double(valid) : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: live_mapping TUM_FOLDER OUTPUT_FOLDER\n");
    return 2;
  }
  const std::vector<Frame> frames = framesOf(io::TumRgbdFolder(argv[1]));
  if (frames.size() < 2) {
    std::fprintf(stderr, "live_mapping: %s has fewer than 2 frames with poses\n", argv[1]);
    return 1;
  }
  const std::string saved = (std::filesystem::path(argv[2]) / "halfway.vdb").string();
  const std::size_t half = frames.size() / 2;

  LiveMap<VoxelMap> live(mapOptions());
  Planner planner(live);
  mapFrames(live, frames, 0, half, planner);
  io::writeVdb(*live.read(), saved);  // from a view: the planner never stops
  planner.stop();
  std::printf("mapped %zu frames while the planner ran %zu queries; saved %s\n", half, planner.queries(), saved.c_str());

  LiveMap<VoxelMap> resumed(io::readVdb(saved));  // the restarted system
  Planner resumed_planner(resumed);
  mapFrames(resumed, frames, half, frames.size(), resumed_planner);
  resumed_planner.stop();
  std::printf("resumed from it and mapped %zu more frames (%zu queries meanwhile)\n", frames.size() - half, resumed_planner.queries());

  VoxelMap uninterrupted(mapOptions());
  for (const Frame& f : frames) insertObservationInto(uninterrupted, *f.observation, &f.robot_pose);
  const std::string a = (std::filesystem::path(argv[2]) / "resumed.vdb").string(), b = (std::filesystem::path(argv[2]) / "one_run.vdb").string();
  io::writeVdb(*resumed.read(), a);
  io::writeVdb(uninterrupted, b);
  const bool same = bytesOf(a) == bytesOf(b);
  std::printf("the resumed map %s the map of one uninterrupted run\n", same ? "equals" : "DIFFERS FROM");
  std::printf("the last camera's view rendered from the map: %.1f %% of its pixels within 10 cm of the frame\n",
              100.0 * renderedAgreement(*resumed.read(), frames.back()));
  const bool ok = same && !planner.wentBack() && !resumed_planner.wentBack() && planner.queries() > 0;
  return ok ? 0 : 1;
}
