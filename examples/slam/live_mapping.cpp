// How a SLAM system uses rangemap, played on the shipped TUM RGB-D frames:
//   - the mapping thread inserts each frame as it arrives, at its ground-truth pose, into a
//     RemappableVoxelMap (which keeps the frames) and publishes the map to a LiveMap;
//   - a planner thread queries the growing map all the while (castRay fans from the camera), each
//     query seeing the map between two whole frames;
//   - halfway, a loop closure corrects the poses of earlier frames: updatePoses brings the map to
//     what the corrected poses give, and the example checks that against a fresh build;
//   - the map is saved to .vdb (from a view, while the planner keeps going), the system
//     "restarts", loads it and maps on;
//   - the resumed map is checked against the map of one uninterrupted run with the corrected
//     poses, and the last camera's view is rendered from the map (the depth image frame-to-model
//     tracking compares with).
// Usage: live_mapping TUM_FOLDER OUTPUT_FOLDER
#include <rangemap/integration/InsertObservation.h>
#include <rangemap/integration/LiveMap.h>
#include <rangemap/integration/RemappableMap.h>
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

/// The same through a map that keeps its frames, publishing it to the live map after each one.
void mapFrames(RemappableVoxelMap& map, LiveMap<VoxelMap>& live, const std::vector<Frame>& frames, std::size_t last, Planner& planner) {
  for (std::size_t i = 0; i < last; ++i) {
    map.insert(ScanId(i), *frames[i].observation, frames[i].robot_pose);
    live.update([&](VoxelMap& published) { published = map.snapshot(); });
    planner.setCamera((frames[i].robot_pose + frames[i].observation->sensorPose).translation());
  }
}

/// A loop closure's correction of frames 1 .. n−1: a small turn and shift growing along them.
std::map<ScanId, Pose3D> loopClosure(std::vector<Frame>& frames, std::size_t n) {
  std::map<ScanId, Pose3D> corrected;
  for (std::size_t i = 1; i < n; ++i) {
    const double share = double(i) / double(n);
    frames[i].robot_pose = Pose3D(0.03 * share, -0.02 * share, 0.0, 0.01 * share, 0.0, 0.0) + frames[i].robot_pose;
    corrected[ScanId(i)] = frames[i].robot_pose;
  }
  return corrected;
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
  RemappableVoxelMap keeping(mapOptions());
  mapFrames(keeping, live, frames, half, planner);
  std::vector<Frame> corrected_frames = frames;
  const RemapStats remapped = keeping.updatePoses(loopClosure(corrected_frames, half));
  live.update([&](VoxelMap& published) { published = keeping.snapshot(); });
  VoxelMap rebuilt(mapOptions());
  for (std::size_t i = 0; i < half; ++i) insertObservationInto(rebuilt, *corrected_frames[i].observation, &corrected_frames[i].robot_pose);
  const std::string remapped_file = (std::filesystem::path(argv[2]) / "remapped.vdb").string(),
                    rebuilt_file = (std::filesystem::path(argv[2]) / "rebuilt.vdb").string();
  io::writeVdb(keeping.map(), remapped_file);
  io::writeVdb(rebuilt, rebuilt_file);
  const bool remapped_exactly = bytesOf(remapped_file) == bytesOf(rebuilt_file);
  std::printf("loop closure: %zu poses corrected (those frames traced again), %zu frames replayed; the map %s a rebuild with the corrected poses\n",
              remapped.scans_retraced, remapped.scans_replayed, remapped_exactly ? "equals" : "DIFFERS FROM");
  io::writeVdb(*live.read(), saved);  // from a view: the planner never stops
  planner.stop();
  std::printf("mapped %zu frames while the planner ran %zu queries; saved %s\n", half, planner.queries(), saved.c_str());

  LiveMap<VoxelMap> resumed(io::readVdb(saved));  // the restarted system
  Planner resumed_planner(resumed);
  mapFrames(resumed, frames, half, frames.size(), resumed_planner);
  resumed_planner.stop();
  std::printf("resumed from it and mapped %zu more frames (%zu queries meanwhile)\n", frames.size() - half, resumed_planner.queries());

  VoxelMap uninterrupted(mapOptions());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Frame& f = i < half ? corrected_frames[i] : frames[i];
    insertObservationInto(uninterrupted, *f.observation, &f.robot_pose);
  }
  const std::string a = (std::filesystem::path(argv[2]) / "resumed.vdb").string(), b = (std::filesystem::path(argv[2]) / "one_run.vdb").string();
  io::writeVdb(*resumed.read(), a);
  io::writeVdb(uninterrupted, b);
  const bool same = bytesOf(a) == bytesOf(b);
  std::printf("the resumed map %s the map of one uninterrupted run\n", same ? "equals" : "DIFFERS FROM");
  std::printf("the last camera's view rendered from the map: %.1f %% of its pixels within 10 cm of the frame\n",
              100.0 * renderedAgreement(*resumed.read(), frames.back()));
  const bool ok = same && remapped_exactly && !planner.wentBack() && !resumed_planner.wentBack() && planner.queries() > 0;
  return ok ? 0 : 1;
}
