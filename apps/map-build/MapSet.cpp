#include "MapSet.h"

#include "CloudFragments.h"

#include <rangemap/maps/VoxelCloud.h>
#include <rangemap/maps/io/OctreeFiles.h>
#include <rangemap/maps/io/OctreeMapSet.h>
#include <rangemap/maps/io/VdbFile.h>
#include <rangemap/maps/io/PcdFile.h>
#include <rangemap/maps/io/PlyFile.h>
#include <rangemap/maps/io/PreviewPng.h>

#include <cmath>
#include <map>
#include <stdexcept>
#include <type_traits>

namespace rangemap::app {
namespace {

std::string extensionOf(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? "" : path.substr(dot);
}

OccupancyOptions occupancyOptions(const MapBuildConfig& c) {
  OccupancyOptions o;
  o.resolution = c.resolution;
  o.max_range_m = c.max_range;
  o.prob_hit = c.prob_hit;
  o.prob_miss = c.prob_miss;
  o.clamp_min = c.clamp_min;
  o.clamp_max = c.clamp_max;
  o.sensor_model = c.sensor_model == "range" ? SensorModel::range_uncertainty : SensorModel::point_hit;
  o.sigma_extent = c.sigma_extent;
  o.validate();
  return o;
}

nlohmann::json statsJson(const InsertStats& s) {
  return {{"points", s.points},
          {"out_of_bounds", s.out_of_bounds},
          {"clipped_at_max_range", s.clipped},
          {"free_updates", s.free_updates},
          {"occupied_updates", s.occupied_updates}};
}

}  // namespace

MapSet::MapSet(const MapBuildConfig& config) : config_(config) {
  bool want_octree = false, want_cloud = false, want_vdb = extensionOf(config.continue_from) == ".vdb";
  for (const auto& out : config.outputs) {
    const std::string ext = extensionOf(out);
    want_octree |= ext == ".bt" || ext == ".ot";
    want_vdb |= ext == ".vdb" || ext == ".mapset";
    want_cloud |= ext == ".pcd" || ext == ".ply" || ext == ".png" || ext == ".html";
  }
  const OccupancyOptions options = occupancyOptions(config);
  const bool range_model = options.sensor_model == SensorModel::range_uncertainty;
  const bool exact_octree = want_octree && (config.octomap_exact || config.colour);
  if (range_model && config.octomap_exact) {
    throw std::invalid_argument("--sensor-model range and --octomap-exact exclude each other: OctoMap's own insertion "
                                "knows only the point-hit model");
  }
  const OctreeOptions octree_options{options, config.octomap_discretize, config.threads};
  if (exact_octree && config.colour) {
    colour_octree_ = std::make_unique<ColourOctree>(octree_options);
  } else if (exact_octree || (want_cloud && config.map == "octree")) {
    octree_ = std::make_unique<OccupancyOctree>(octree_options);
  }
  if ((config.octomap_compress_ml || config.octomap_simple) && !octree_) {
    throw std::invalid_argument(std::string(config.octomap_simple ? "--octomap-simple fills" : "--octomap-compress-ml compresses") +
                                " the octree: write .bt/.ot (or .pcd/.ply/.png of --map octree)");
  }
  if ((want_octree && !exact_octree) || (want_cloud && config.map == "voxel") || want_vdb) {
    const VoxelInsertion insertion = config.insertion == "projective" ? VoxelInsertion::projective : VoxelInsertion::ray_casting;
    voxels_ = std::make_unique<VoxelMap>(VoxelMapOptions{options, config.discretize, config.colour, config.threads, insertion});
  }
  if (want_cloud && config.map == "points") {
    PointCloudMapOptions po;
    po.colour = config.colour;
    points_ = std::make_unique<PointCloudMap>(po);
  }
  if (config.insertion == "projective") checkProjective();
  if (!config.continue_from.empty()) continueFrom(config.continue_from, octree_options);
  fields_.colours = config.colour;
  fields_.sigmas = range_model;
  fields_.exact_points = config.octomap_exact;
}

void MapSet::checkProjective() const {
  // Depth images go whole to the voxel map: every other map, colour and --bbox take points.
  if (!voxels_ || octree_ || colour_octree_ || points_ || config_.colour || config_.bbox.size() == 6) {
    throw std::invalid_argument("--insertion projective builds the voxel map alone: not with --octomap-exact, --colour, "
                                "--map octree|points or --bbox");
  }
}

void MapSet::continueFrom(const std::string& path, const OctreeOptions& options) {
  if (extensionOf(path) == ".vdb") return continueVoxelMapFrom(path);
  const bool ot = extensionOf(path) == ".ot" || path.ends_with(".ot.gz");
  if (config_.colour && !ot) throw std::invalid_argument("--continue with --colour needs the map's .ot: a .bt holds no colour");
  if (config_.colour && !colour_octree_) {
    throw std::invalid_argument("--continue with --colour needs --octomap-exact (the voxel map's .ot holds no colour)");
  }
  if (colour_octree_) {
    colour_octree_.reset(new ColourOctree(io::readColourOt(path, options)));
    checkContinuedResolution(path, colour_octree_->resolution());
    if (voxels_) *voxels_ = toVoxelMap(*colour_octree_, voxels_->options());
    return;
  }
  auto tree = std::make_unique<OccupancyOctree>(ot ? io::readOt(path, options) : io::readBt(path, options));
  checkContinuedResolution(path, tree->resolution());
  // The voxel map continues from the tree's log-odds (hit counts start at 0: OctoMap keeps none).
  if (voxels_) *voxels_ = toVoxelMap(*tree, voxels_->options());
  if (octree_) octree_ = std::move(tree);
}

void MapSet::continueVoxelMapFrom(const std::string& path) {
  if (octree_ || colour_octree_) {
    throw std::invalid_argument("--continue " + path + ": a .vdb holds a voxel map; the octree of --octomap-exact or --colour .bt/.ot "
                                "continues from its .ot");
  }
  VoxelMap read = io::readVdb(path, config_.threads);
  const VoxelMapOptions &file = read.options(), &wanted = voxels_->options();
  const OccupancyOptions &a = file.occupancy, &b = wanted.occupancy;
  checkContinuedResolution(path, a.resolution);
  auto differs = [&](bool same, const char* what) {
    if (!same) throw std::invalid_argument("--continue: " + path + " was built with another " + what + " than this run's");
  };
  differs(a.prob_hit == b.prob_hit && a.prob_miss == b.prob_miss, "hit/miss probability");
  differs(a.clamp_min == b.clamp_min && a.clamp_max == b.clamp_max && a.occupancy_threshold == b.occupancy_threshold,
          "clamping or occupancy threshold");
  differs(a.sensor_model == b.sensor_model && a.sigma_extent == b.sigma_extent && a.max_range_m == b.max_range_m,
          "sensor model or --max-range");
  differs(file.colour == wanted.colour && file.discretize == wanted.discretize && file.insertion == wanted.insertion,
          "--colour, --discretize or --insertion");
  *voxels_ = std::move(read);
}

void MapSet::checkContinuedResolution(const std::string& path, double resolution) const {
  if (std::abs(resolution - config_.resolution) > 1e-9 * config_.resolution) {
    throw std::invalid_argument("--continue: " + path + " has resolution " + std::to_string(resolution) + " m, --resolution is " +
                                std::to_string(config_.resolution) + " m");
  }
}

bool MapSet::wantsDepthImages() const { return voxels_ && voxels_->wantsDepthImages(); }

bool MapSet::insertDepthImage(const DepthImageView& image, InsertStats* stats) {
  InsertStats s;
  const bool changed = voxels_->insertDepthImage(image, &s);
  trajectory_.push_back(image.T_map_sensor.translation());
  voxel_stats_ += s;
  if (stats) *stats += s;
  return changed;
}

const Scan& MapSet::cropped(const Scan& scan) {
  if (config_.bbox.size() != 6) return scan;
  const Eigen::Vector3f lo(float(config_.bbox[0]), float(config_.bbox[1]), float(config_.bbox[2]));
  const Eigen::Vector3f hi(float(config_.bbox[3]), float(config_.bbox[4]), float(config_.bbox[5]));
  crop_.clear();
  crop_.origin = scan.origin;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3f& p = scan.points[i];
    if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) {
      ++outside_box_;
      continue;
    }
    crop_.points.push_back(p);
    if (scan.hasColours()) crop_.colours.push_back(scan.colours[i]);
    if (scan.hasSigmas()) crop_.sigmas.push_back(scan.sigmas[i]);
  }
  for (const Eigen::Vector3f& end : scan.free_ends) {
    if ((end.array() >= lo.array()).all() && (end.array() <= hi.array()).all()) crop_.free_ends.push_back(end);
  }
  return crop_;
}

std::optional<CastScan> MapSet::castScan(const Scan& scan) const {
  if (!endVoxelGrid()) return std::nullopt;
  return voxels_->castScan(scan);
}

bool MapSet::insertScan(const Scan& input, InsertStats* stats) { return insertScan(input, std::nullopt, stats); }

bool MapSet::insertScan(const Scan& input, std::optional<CastScan> cast, InsertStats* stats) {
  trajectory_.push_back(input.origin.cast<double>());
  const Scan& scan = cropped(input);
  if (tiles_) {
    InsertStats s;
    const bool changed = insertInTiles(scan, s);
    if (stats) *stats += s;
    return changed;
  }
  bool changed = false;
  auto insert = [&](auto& map, InsertStats& own, bool ray_by_ray = false) {
    if (!map) return;
    InsertStats s;
    using Map = std::remove_reference_t<decltype(*map)>;
    if constexpr (std::is_same_v<Map, OccupancyOctree>) {
      changed |= ray_by_ray ? map->insertScanRayByRay(scan, &s) : map->insertScan(scan, &s);
    } else if constexpr (std::is_same_v<Map, VoxelMap>) {
      changed |= cast ? map->insertScan(scan, std::move(*cast), &s) : map->insertScan(scan, &s);
    } else {
      changed |= map->insertScan(scan, &s);
    }
    own += s;
    if (stats) *stats += s;
  };
  insert(voxels_, voxel_stats_);
  insert(octree_, octree_stats_, config_.octomap_simple);
  if (octree_ && config_.octomap_compress_ml) octree_->toMaxLikelihood();
  insert(colour_octree_, colour_stats_);
  insert(points_, point_stats_);
  return changed;
}

void MapSet::writeOutputs(const std::function<std::string(const std::string&)>& temporary) const {
  auto cloud = [&]() -> MapCloud {
    if (config_.map == "points") return downsampledPoints();
    if (config_.map == "octree") return colour_octree_ ? occupiedVoxelCentres(*colour_octree_) : occupiedVoxelCentres(*octree_);
    return occupiedVoxelCentres(*voxels_);
  };
  std::optional<MapCloud> cached_cloud;
  auto the_cloud = [&]() -> const MapCloud& {
    if (!cached_cloud) cached_cloud = cloud();
    return *cached_cloud;
  };
  for (const auto& out : config_.outputs) {
    const std::string ext = extensionOf(out), tmp = temporary(out);
    if (ext == ".bt") {
      if (colour_octree_) {
        io::writeBt(*colour_octree_, tmp);
      } else if (octree_) {
        io::writeBt(*octree_, tmp);
      } else {
        io::writeBt(*voxels_, tmp);
      }
    } else if (ext == ".ot") {
      if (colour_octree_) {
        io::writeOt(*colour_octree_, tmp);
      } else if (octree_) {
        io::writeOt(*octree_, tmp);
      } else {
        io::writeOt(*voxels_, tmp);
      }
    } else if (ext == ".pcd" || ext == ".ply" || ext == ".png") {
      writeCloudOutput(the_cloud(), ext, tmp, config_);
    } else if (ext == ".html") {
      io::writeHtmlView(view(), tmp);
    } else if (ext == ".vdb") {
      io::writeVdb(*voxels_, tmp);
    } else if (ext == ".mapset") {
      io::writeOctreeMapSet(*voxels_, tmp);
    }
  }
}

MapCloud MapSet::downsampledPoints() const {
  PointCloudMap copy = *points_;
  copy.voxelDownsample(config_.resolution);
  return asMapCloud(copy);
}

io::MapView MapSet::view() const {
  io::MapView v;
  if (config_.map == "points") {
    const MapCloud cloud = downsampledPoints();
    v.resolution = config_.resolution;
    for (const auto& p : cloud.points) v.occupied.push_back({(p.cast<double>() / config_.resolution).array().floor().cast<int>(), 0});
    v.colours = cloud.colours;
  } else if (config_.map == "octree") {
    v = colour_octree_ ? io::mapViewOf(*colour_octree_) : io::mapViewOf(*octree_);
  } else {
    v = io::mapViewOf(*voxels_);
  }
  v.trajectory = trajectory_;
  InsertStats all = voxel_stats_;
  for (const InsertStats* s : {&octree_stats_, &colour_stats_, &point_stats_}) all.points = std::max(all.points, s->points);
  v.statistics = {{"frames", std::to_string(trajectory_.size())},
                  {"points inserted", std::to_string(all.points)},
                  {"occupied cells", std::to_string(v.occupied.size())},
                  {"free cells", std::to_string(v.free.size())},
                  {"resolution", std::to_string(config_.resolution) + " m"},
                  {"map", config_.map + (config_.octomap_exact ? " (octomap-exact)" : "")},
                  {"configuration", config_.toJson().dump()}};
  return v;
}

nlohmann::json MapSet::summary() const {
  nlohmann::json j = nlohmann::json::object();
  if (voxels_) {
    j["voxel_map"] = {{"known_voxels", voxels_->knownVoxelCount()},
                      {"blocks", voxels_->blockCount()},
                      {"memory_bytes", voxels_->memoryUsage()},
                      {"updates", statsJson(voxel_stats_)}};
  }
  if (octree_) {
    j["octree"] = {{"leaves", octree_->leafCount()},
                   {"nodes", octree_->octree().size()},
                   {"memory_bytes", octree_->memoryUsage()},
                   {"octomap_exact", true},
                   {"updates", statsJson(octree_stats_)}};
  }
  if (colour_octree_) {
    j["colour_octree"] = {{"leaves", colour_octree_->octree().getNumLeafNodes()},
                          {"nodes", colour_octree_->octree().size()},
                          {"memory_bytes", colour_octree_->octree().memoryUsage()},
                          {"updates", statsJson(colour_stats_)}};
  }
  if (points_) {
    j["point_cloud"] = {{"points", points_->size()},
                        {"memory_bytes", points_->size() * (sizeof(Eigen::Vector3f) + (config_.colour ? 3 : 0))},
                        {"updates", statsJson(point_stats_)}};
  }
  return j;
}

}  // namespace rangemap::app
