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
      : config_(config), frames_(in_flight), inv_resolution_(1.0 / config.resolution) {}

  bool insertScan(const Scan& scan, InsertStats*) {
    auto [index, pose] = frames_.pop();
    std::unordered_map<std::uint64_t, double> cost;
    const Eigen::Vector3d o = scan.origin.cast<double>();
    for (std::size_t i = 0; i < scan.points.size(); ++i) {
      const double band = scan.hasSigmas() ? config_.sigma_extent * double(scan.sigmas[i]) : 0.0;
      addRay(o, scan.points[i].cast<double>(), band, 1.0, cost);
    }
    for (const Eigen::Vector3f& end : scan.free_ends) addRay(o, end.cast<double>(), 0.0, 0.0, cost);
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
  /// The tiles of the box of the ray's voxels (one voxel wider: the walk's rounding; beyond the
  /// end by the range model's band), each with its share of the ray's length and the end point.
  void addRay(const Eigen::Vector3d& o, Eigen::Vector3d end, double band, double end_cost,
              std::unordered_map<std::uint64_t, double>& cost) const {
    const double length = (end - o).norm();
    if (!std::isfinite(length)) return;
    if (config_.max_range > 0 && length > config_.max_range) end = o + (end - o) * (config_.max_range / length);
    if (band > 0 && length > 0) end += (end - o) * (band / length);
    const int margin = 1 + (band > 0 ? int(std::ceil(band * inv_resolution_)) : 0);
    const Eigen::Array3d a = (o * inv_resolution_).array().floor(), b = (end * inv_resolution_).array().floor();
    const int shift = OctreeTile::kTreeDepth - config_.tiling.tile_depth;
    Eigen::Array3i lo, hi;
    for (int k = 0; k < 3; ++k) {
      const double l = std::clamp(std::min(a[k], b[k]) - margin + kKeyOffset, 0.0, double(kKeyMax));
      const double h = std::clamp(std::max(a[k], b[k]) + margin + kKeyOffset, 0.0, double(kKeyMax));
      lo[k] = int(l) >> shift, hi[k] = int(h) >> shift;
    }
    const double tiles = double((hi - lo + 1).prod());
    const double share = length * inv_resolution_ / tiles;
    const Eigen::Array3d e = (end * inv_resolution_).array().floor() + kKeyOffset;
    const bool end_inside = (e >= 0).all() && (e <= kKeyMax).all();
    const Eigen::Array3i end_tile = end_inside ? Eigen::Array3i(e.cast<int>() / (1 << shift)) : Eigen::Array3i::Constant(-1);
    for (int z = lo.z(); z <= hi.z(); ++z) {
      for (int y = lo.y(); y <= hi.y(); ++y) {
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const bool is_end = x == end_tile.x() && y == end_tile.y() && z == end_tile.z();
          cost[rangemap::detail::mortonOf(unsigned(x), unsigned(y), unsigned(z))] += share + (is_end ? end_cost : 0.0);
        }
      }
    }
  }

  const MapBuildConfig& config_;
  FramesInFlight& frames_;
  double inv_resolution_;
};

/// Largest first, each to the group with the least cost so far (ties: the lowest group).
void packGroups(std::vector<PlannedTile>& tiles, int groups) {
  std::vector<std::size_t> order(tiles.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return tiles[a].cost > tiles[b].cost; });
  std::vector<double> load(std::size_t(groups), 0.0);
  for (std::size_t i : order) {
    const auto g = std::size_t(std::min_element(load.begin(), load.end()) - load.begin());
    tiles[i].group = int(g);
    load[g] += tiles[i].cost;
  }
}

}  // namespace

void checkTileable(const MapBuildConfig& c) {
  for (const std::string& out : c.outputs) {
    if (!out.ends_with(".bt") && !out.ends_with(".ot")) {
      throw std::invalid_argument("a tiled build writes .bt and .ot maps; '" + out + "' is neither (build it in one process)");
    }
  }
  if (c.colour) throw std::invalid_argument("a tiled build does not keep colour (--colour)");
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
  if (counts.used == 0) throw FileError(config.input, "no frame could be used (" + std::to_string(counts.read) + " read)");

  TilePlan plan;
  plan.config = config;
  plan.tile_depth = config.tiling.tile_depth;
  plan.groups = config.tiling.groups;
  std::map<std::uint64_t, double> all;  // Morton order at one depth: the tree's depth-first order
  for (const auto& scan : index.scan_costs) {
    for (const auto& [code, c] : scan) all[code] += c;
  }
  std::unordered_map<std::uint64_t, std::uint32_t> position;
  for (const auto& [code, c] : all) {
    position[code] = std::uint32_t(plan.tiles.size());
    plan.tiles.push_back({{plan.tile_depth, code}, c, 0});
  }
  for (std::size_t f = 0; f < index.frames.size(); ++f) {
    PlannedFrame& frame = index.frames[f];
    for (const auto& [code, c] : index.scan_costs[f]) frame.tiles.push_back(position[code]);
    std::sort(frame.tiles.begin(), frame.tiles.end());
  }
  plan.frames = std::move(index.frames);
  packGroups(plan.tiles, plan.groups);
  plan.plan_summary = {{"frames", {{"read", counts.read}, {"used", counts.used}, {"not_selected", counts.not_selected}, {"skipped", counts.skipped}}},
                       {"points", {{"inserted", totals.scan.points}, {"invalid", totals.scan.invalid}}},
                       {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}};
  return plan;
}

}  // namespace rangemap::app
