#include "Planner.h"

#include "Input.h"
#include "Interrupt.h"
#include "PosedFrames.h"

#include <rangemap/files/FileError.h>
#include <rangemap/integration/BatchInsert.h>
#include <rangemap/maps/Morton.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

namespace rangemap::app {
namespace {

constexpr int kKeyOffset = 1 << (OctreeTile::kTreeDepth - 1);
constexpr int kKeyMax = (1 << OctreeTile::kTreeDepth) - 1;

/// Costs are gathered this many levels below the tile depth, so that a tile too costly for one
/// group can be split into its children.
constexpr int kSplitLevels = 2;

int fineDepth(int tile_depth) { return std::min(tile_depth + kSplitLevels, OctreeTile::kMaxDepth); }

/// The frames handed to the batch insertion and not yet inserted: the first stage of its
/// pipeline adds them, the last takes them, on different threads.
class FramesInFlight {
 public:
  void push(std::size_t index, const Pose3D& pose) {
    const std::lock_guard<std::mutex> lock(mutex_);
    frames_.emplace_back(index, pose);
  }
  std::pair<std::size_t, Pose3D> pop() {
    const std::lock_guard<std::mutex> lock(mutex_);
    auto f = frames_.front();
    frames_.pop_front();
    return f;
  }

 private:
  std::mutex mutex_;
  std::deque<std::pair<std::size_t, Pose3D>> frames_;
};

/// A MetricMap that maps nothing: it records, for each scan, the tiles its rays may reach and
/// what each costs.
class ScanTiles {
 public:
  ScanTiles(const MapBuildConfig& config, FramesInFlight& in_flight)
      : config_(config), frames_(in_flight), inv_resolution_(1.0 / config.resolution), depth_(fineDepth(config.tiling.tile_depth)) {}

  bool insertScan(const Scan& scan, InsertStats*) {
    auto [index, pose] = frames_.pop();
    const Eigen::Vector3d o = scan.origin.cast<double>();
    std::unordered_map<std::uint64_t, RayBundle> bundles;
    VoxelIndex origin_voxel;
    if (voxelIndexOf(o, inv_resolution_, origin_voxel)) {
      for (std::size_t i = 0; i < scan.points.size(); ++i) {
        const double band = scan.hasSigmas() ? config_.sigma_extent * double(scan.sigmas[i]) : 0.0;
        addRay(o, origin_voxel, scan.points[i].cast<double>(), band, 1.0, bundles);
      }
      for (const Eigen::Vector3f& end : scan.free_ends) addRay(o, origin_voxel, end.cast<double>(), 0.0, 0.0, bundles);
    }
    std::unordered_map<std::uint64_t, double> cost;
    for (const auto& [end_tile, bundle] : bundles) {
      const std::vector<OctreeTile> tiles = OctreeTile::overlapping(bundle.reach, depth_);
      for (const OctreeTile& t : tiles) cost[t.code] += bundle.voxels / double(tiles.size()) + (t.code == end_tile ? bundle.ends : 0.0);
    }
    frames.push_back({index, pose, {}});
    scan_costs.emplace_back(cost.begin(), cost.end());
    std::sort(scan_costs.back().begin(), scan_costs.back().end());
    return false;
  }
  Eigen::Vector3d mapOrigin() const { return Eigen::Vector3d::Zero(); }
  ScanFields scanFields() const {
    return {false, config_.sensor_model == "range", config_.octomap_exact};
  }

  std::vector<PlannedFrame> frames;
  std::vector<std::vector<std::pair<std::uint64_t, double>>> scan_costs;  // per frame: tile code, cost

 private:
  /// The rays of a scan that end in one tile: the box of the voxels they may update (the union
  /// of their rayReach boxes), the voxels they cross and their end points.
  struct RayBundle {
    KeyBox reach;
    double voxels = 0, ends = 0;
  };

  /// Adds a ray to the bundle of its end's tile: the tiles of a bundle's box are found once, not
  /// once a ray (a frame's rays from one origin end in a few hundred tiles).
  void addRay(const Eigen::Vector3d& o, const VoxelIndex& origin_voxel, const Eigen::Vector3d& end, double band, double end_cost,
              std::unordered_map<std::uint64_t, RayBundle>& bundles) const {
    const KeyBox box = rayReach(o, end, config_.resolution, config_.max_range, band);
    if (box.empty()) return;
    // The box's corners are the origin's and the end's voxels, each moved out by the same margin.
    const VoxelIndex end_voxel = box.lo + box.hi - origin_voxel;
    const std::optional<OctreeTile> end_tile = OctreeTile::containing(end_voxel, depth_);
    RayBundle& b = bundles[end_tile ? end_tile->code : ~std::uint64_t{0}];
    b.reach.add(box);
    b.voxels += std::min((end - o).norm(), config_.max_range > 0 ? config_.max_range : 1e300) * inv_resolution_;
    b.ends += end_cost;
  }

  const MapBuildConfig& config_;
  FramesInFlight& frames_;
  double inv_resolution_;
  int depth_;
};

/// The plan's tiles from the costs of the tiles `levels` below them (Morton order): a tile that
/// costs more than `target` is split into its children, down to the finest level. `final_of`
/// gets, for each fine tile, the index of the tile that holds it.
class TileSplitter {
 public:
  TileSplitter(const std::vector<std::pair<std::uint64_t, double>>& fine, int fine_depth, double target)
      : fine_(fine), fine_depth_(fine_depth), target_(target) {}

  void split(int depth, std::vector<PlannedTile>& tiles, std::unordered_map<std::uint64_t, std::uint32_t>& final_of) {
    tiles_ = &tiles, final_of_ = &final_of;
    forEachRun(0, fine_.size(), depth, [&](std::size_t lo, std::size_t hi, std::uint64_t code) { place(lo, hi, depth, code); });
  }

 private:
  template <class Visit>
  void forEachRun(std::size_t lo, std::size_t hi, int depth, Visit visit) const {
    const int shift = 3 * (fine_depth_ - depth);
    for (std::size_t i = lo; i < hi;) {
      const std::uint64_t code = fine_[i].first >> shift;
      std::size_t j = i + 1;
      while (j < hi && (fine_[j].first >> shift) == code) ++j;
      visit(i, j, code);
      i = j;
    }
  }

  void place(std::size_t lo, std::size_t hi, int depth, std::uint64_t code) {
    double cost = 0;
    for (std::size_t i = lo; i < hi; ++i) cost += fine_[i].second;
    if (cost > target_ && depth < fine_depth_) {
      forEachRun(lo, hi, depth + 1, [&](std::size_t a, std::size_t b, std::uint64_t c) { place(a, b, depth + 1, c); });
      return;
    }
    for (std::size_t i = lo; i < hi; ++i) (*final_of_)[fine_[i].first] = std::uint32_t(tiles_->size());
    tiles_->push_back({{depth, code}, cost, 0});
  }

  const std::vector<std::pair<std::uint64_t, double>>& fine_;
  int fine_depth_;
  double target_;
  std::vector<PlannedTile>* tiles_ = nullptr;
  std::unordered_map<std::uint64_t, std::uint32_t>* final_of_ = nullptr;
};

/// Runs of consecutive tiles (the tree's depth-first order keeps each group's tiles together in
/// space, so that a frame reaches few groups) of about equal cost.
void packGroups(std::vector<PlannedTile>& tiles, int groups, double total) {
  const double share = total / groups;
  double before = 0;
  int g = 0;
  for (PlannedTile& t : tiles) {
    if (g < groups - 1 && before + t.cost / 2 > share * (g + 1)) ++g;
    t.group = g;
    before += t.cost;
  }
}

}  // namespace

void checkTileable(const MapBuildConfig& c) {
  bool cloud = false;
  for (const std::string& out : c.outputs) {
    const bool octree = out.ends_with(".bt") || out.ends_with(".ot");
    cloud |= out.ends_with(".pcd") || out.ends_with(".ply") || out.ends_with(".png");
    if (!octree && !out.ends_with(".pcd") && !out.ends_with(".ply") && !out.ends_with(".png")) {
      throw std::invalid_argument("a tiled build writes .bt, .ot, .pcd, .ply and .png; '" + out + "' is none of them (build it in one process)");
    }
  }
  if (cloud && c.map == "points") throw std::invalid_argument("a tiled build's .pcd/.ply/.png come from --map voxel or octree, not points");
  if (c.colour) throw std::invalid_argument("a tiled build does not keep colour (--colour)");
  if (c.octomap_compress_ml) throw std::invalid_argument("a tiled build cannot compress after every scan (--octomap-compress-ml)");
  if (c.octomap_simple) throw std::invalid_argument("a tiled build traces scans as sets of voxels, not ray by ray (--octomap-simple)");
  if (!c.continue_from.empty()) throw std::invalid_argument("a tiled build cannot --continue a map");
  if (c.insertion == "projective") throw std::invalid_argument("a tiled build ray-casts (not --insertion projective)");
  if (c.tiling.tile_depth < 0 || c.tiling.tile_depth > OctreeTile::kMaxDepth) {
    throw std::invalid_argument("--tile-depth must be in 0.." + std::to_string(OctreeTile::kMaxDepth));
  }
  if (c.tiling.groups < 1) throw std::invalid_argument("--groups must be at least 1");
}

TilePlan planTiles(const MapBuildConfig& config) {
  checkTileable(config);
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<FrameSource> source = openInput(config);
  const RobotPoses poses = robotPosesOf(*source, config);
  FramesInFlight in_flight;
  ScanTiles index(config, in_flight);
  FrameCounts counts;
  Progress progress(source->sizeHint(), !config.quiet);
  const ObservationInsertStats totals = insertObservations(
      index, posedFrames(*source, config, poses, counts, progress, [&](const Frame& f, const Pose3D& p) { in_flight.push(f.index, p); }),
      batchOptions(config));
  progress.finish(counts.read);
  if (interrupted()) throw std::runtime_error("interrupted while planning");
  if (counts.used == 0) throw FileError(config.input, noFrameUsed(counts, *source));

  TilePlan plan;
  plan.config = config;
  plan.tile_depth = config.tiling.tile_depth;
  plan.groups = config.tiling.groups;
  std::map<std::uint64_t, double> all;  // Morton order at one depth: the tree's depth-first order
  for (const auto& scan : index.scan_costs) {
    for (const auto& [code, c] : scan) all[code] += c;
  }
  const std::vector<std::pair<std::uint64_t, double>> fine(all.begin(), all.end());
  double total = 0;
  for (const auto& [code, c] : fine) total += c;
  std::unordered_map<std::uint64_t, std::uint32_t> final_of;
  TileSplitter(fine, fineDepth(plan.tile_depth), total / plan.groups).split(plan.tile_depth, plan.tiles, final_of);
  for (std::size_t f = 0; f < index.frames.size(); ++f) {
    PlannedFrame& frame = index.frames[f];
    for (const auto& [code, c] : index.scan_costs[f]) frame.tiles.push_back(final_of.at(code));
    std::sort(frame.tiles.begin(), frame.tiles.end());
    frame.tiles.erase(std::unique(frame.tiles.begin(), frame.tiles.end()), frame.tiles.end());
  }
  plan.frames = std::move(index.frames);
  packGroups(plan.tiles, plan.groups, total);
  plan.plan_summary = {{"frames", {{"read", counts.read}, {"used", counts.used}, {"not_selected", counts.not_selected}, {"skipped", counts.skipped}}},
                       {"points", {{"inserted", totals.scan.points}, {"invalid", totals.scan.invalid}}},
                       {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}};
  return plan;
}

}  // namespace rangemap::app
