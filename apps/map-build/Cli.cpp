#include "Cli.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>

#ifndef RANGEMAP_VERSION
#define RANGEMAP_VERSION "unknown"
#endif

namespace rangemap::app {
namespace {

constexpr const char* kExamples = R"(Examples:
  # TUM RGB-D folder (its groundtruth.txt gives the poses) to an OctoMap, a cloud and a preview
  map-build data/tum_rgbd_fr1_rpy_10 -o map.bt -o map.pcd -o map.png

  # the same, bit-identical to OctoMap's own insertPointCloud, 2 cm voxels, 2 threads
  map-build data/tum_rgbd_fr1_rpy_10 --octomap-exact --resolution 0.02 --threads 2 -o map.ot

  # a KITTI sequence with its poses, every second scan, LiDAR range cut at 50 m
  map-build kitti/sequences/00 --poses kitti/poses/00.txt --every 2 --max-range 50 -o map.pcd

  # an MRPT rawlog plus a TUM-format trajectory, settings from a file, statistics as JSON
  map-build run.rawlog --poses run_poses.txt --config build.json --stats stats.json -o map.bt

  # a 2D laser rawlog posed by its own odometry (dead reckoning), and an MRPT simplemap (its
  # keyframe poses), to 5 cm maps
  map-build laser.rawlog --poses odometry --resolution 0.05 -o map.bt
  map-build run.simplemap.gz --resolution 0.05 -o map.bt -o map.png

  # an OctoMap scan graph, as graph2tree -i scans.graph -o map.bt -res 0.1 -m 20 builds it
  map-build scans.graph --octomap-exact --resolution 0.1 --max-range 20 -o map.bt
  # the plain-text scan log log2graph reads ("NODE x y z roll pitch yaw", then "x y z" lines)
  map-build scans.log --octomap-exact --resolution 0.1 -o map.bt

  # a folder of .pcd scans in the sensor frame, posed by their VIEWPOINTs, or by a trajectory
  # (KITTI format: line i is file i in name order; TUM: by the time in each file's name)
  map-build scans/ --resolution 0.1 -o map.bt
  map-build scans/ --poses poses.txt --resolution 0.1 -o map.bt

  # what an input holds
  map-build --info run.rawlog --json

  # in tiles, on a Slurm cluster: byte for byte the one-process map (see also plan, tile, merge)
  map-build kitti/sequences/00 --max-range 50 --resolution 0.1 -o map.bt --executor slurm --groups 32 \
      --max-parallel 8 --sbatch=--partition=big

Config files are JSON objects whose keys are long option names, e.g.
  {"resolution": 0.1, "max-range": 4.0, "map": "points"}
--set key=value sets one of them; the command line overrides both.
Exit codes: 0 success, 1 runtime error, 2 usage error.)";

/// The check of a floating-point option: a finite number for which `holds` is true. CLI11's own
/// checks (Range, PositiveNumber) let NaN through, as every comparison with it is false, and
/// print an open bound as the largest double.
CLI::Validator realNumber(const std::string& what, std::function<bool(double)> holds = [](double) { return true; }) {
  return CLI::Validator(
      [what, holds = std::move(holds)](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || !holds(v)) return "'" + text + "' is not " + what;
        return {};
      },
      what);
}

/// "key": value pairs of a JSON object turned into "--key value ..." arguments.
std::vector<std::string> jsonToArgs(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw CLI::ValidationError("--config", source + ": expected a JSON object");
  std::vector<std::string> args;
  for (const auto& [key, value] : j.items()) {
    if (value.is_boolean()) {
      args.push_back("--" + key + "=" + (value.get<bool>() ? "true" : "false"));
    } else if (value.is_array()) {
      args.push_back("--" + key);
      for (const auto& v : value) args.push_back(v.is_string() ? v.get<std::string>() : v.dump());
    } else {
      args.push_back("--" + key);
      args.push_back(value.is_string() ? value.get<std::string>() : value.dump());
    }
  }
  return args;
}

/// Finds --config FILE and --set k=v in argv and turns them into leading arguments, so that the
/// rest of the command line overrides them.
std::vector<std::string> presetArgs(int argc, char** argv) {
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool is_config = a == "--config" || a.rfind("--config=", 0) == 0;
    const bool is_set = a == "--set" || a.rfind("--set=", 0) == 0;
    if (!is_config && !is_set) continue;
    std::string value = a.find('=') != std::string::npos ? a.substr(a.find('=') + 1) : (i + 1 < argc ? argv[++i] : "");
    if (is_config) {
      std::ifstream in(value);
      if (!in) throw CLI::ValidationError("--config", value + ": cannot open");
      nlohmann::json j;
      try {
        in >> j;
      } catch (const nlohmann::json::exception& e) {
        throw CLI::ValidationError("--config", value + ": " + e.what());
      }
      const auto more = jsonToArgs(j, value);
      args.insert(args.end(), more.begin(), more.end());
    } else {
      const auto eq = value.find('=');
      if (eq == std::string::npos || eq == 0) throw CLI::ValidationError("--set", "expected key=value, got '" + value + "'");
      args.push_back("--" + value.substr(0, eq));
      args.push_back(value.substr(eq + 1));
    }
  }
  return args;
}

/// The options of a tiled build (plan, --executor).
void addTilingOptions(CLI::App& app, TilingConfig& t, bool plan) {
  if (!plan) {
    app.add_option("--executor", t.executor,
                   "build the map in tiles: local (a pool of processes) or slurm (jobs on a Slurm cluster); the map is byte for "
                   "byte the one-process map")
        ->check(CLI::IsMember({"local", "slurm"}));
    app.add_option("--workers", t.workers, "local: tile jobs at once (0: the hardware threads)")->check(CLI::Range(0, 1024));
    app.add_option("--plan-dir", t.plan_dir, "where the plan, tile fragments and logs go (default: beside the first output)");
    app.add_option("--max-parallel", t.max_parallel, "slurm: tile tasks running at once (the job array's %K)")->check(CLI::Range(0, 1 << 20));
    app.add_option("--sbatch", t.sbatch, "slurm: an option for every sbatch, e.g. --sbatch=--partition=big (repeatable)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
        ->allow_extra_args(false);
    app.add_flag("--keep-plan", t.keep_plan, "keep the plan folder after a successful tiled build");
  }
  app.add_option("--tile-depth", t.tile_depth, "tiled build: depth of the tiles in OctoMap's tree (0..13; 10: 1024 voxels a side)")
      ->check(CLI::Range(0, 13));
  app.add_option("--groups", t.groups, "tiled build: tile jobs (0: the workers, or 8 on slurm)")->check(CLI::Range(0, 1 << 20));
}

}  // namespace

std::optional<TileStepArgs> parseTileStep(const std::string& step, int argc, char** argv, int& exit_code) {
  TileStepArgs a;
  CLI::App app{step == "tile" ? "map-build tile: builds one group of a tile plan's tiles (map-build plan) into fragments"
                              : step == "merge" ? "map-build merge: writes the maps of a tile plan from its tiles' fragments"
                                                : "map-build plan --request: plans from the request a tiled build left in the folder"};
  app.add_option("plan_dir", a.plan_dir, "the plan folder")->required();
  app.add_flag("-q,--quiet", a.quiet, "no progress and no summary");
  if (step == "tile") {
    app.add_option("--group", a.group, "the group to build (default: $SLURM_ARRAY_TASK_ID)")->check(CLI::NonNegativeNumber);
    app.add_option("--threads", a.threads, "worker threads (0: all)")->check(CLI::Range(0, 1024));
  }
  if (step == "plan") app.add_flag("--request", a.request, "read the options from PLAN_DIR/request.json")->required();
  try {
    app.parse(argc, argv);
    if (step == "tile" && !a.group) {
      const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
      if (!task) throw CLI::RequiredError("--group (or SLURM_ARRAY_TASK_ID)");
      try {
        a.group = std::stoi(task);
      } catch (const std::exception&) {
        throw CLI::ValidationError("SLURM_ARRAY_TASK_ID", std::string("'") + task + "' is not a group number");
      }
    }
  } catch (const CLI::ParseError& e) {
    exit_code = app.exit(e) == 0 ? 0 : 2;
    return std::nullopt;
  }
  return a;
}

std::optional<MapBuildConfig> parseCommandLine(int argc, char** argv, int& exit_code, bool plan) {
  MapBuildConfig c;
  CLI::App app{"map-build: builds metric maps (OctoMap .bt/.ot, .pcd, .ply, .png, a 3D view .html) from range and depth logs\n"
               "(MRPT .rawlog and .simplemap, TUM RGB-D folders, KITTI odometry sequences, OctoMap .graph scan graphs and plain-text scan logs, folders of .pcd/.ply scans) and their poses."};
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.footer(kExamples);
  app.set_version_flag("--version", std::string("map-build (rangemap) ") + RANGEMAP_VERSION);
  app.add_option("input", c.input, "rawlog, simplemap, .graph or scan log file, TUM RGB-D folder, KITTI sequence folder or a folder of .pcd/.ply scans")->required();
  if (plan) app.add_option("plan_dir", c.tiling.plan_dir, "the plan folder to write")->required();
  addTilingOptions(app, c.tiling, plan);
  app.add_option("--format", c.format, "input type (default: detected from the content)")
      ->check(CLI::IsMember({"auto", "rawlog", "simplemap", "tum", "kitti", "graph", "scanlog", "clouds"}));
  app.add_option("--poses", c.poses, "trajectory file (TUM: t tx ty tz qx qy qz qw; KITTI: 12 numbers), or 'odometry': a rawlog's own odometry, dead-reckoned");
  app.add_option("-o,--output", c.outputs, "output map; the extension picks the format: .bt .ot .vdb .pcd .ply .png .html, or .mapset (a folder of .bt super-tiles, for maps beyond OctoMap's keys)")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_flag("--info", c.info, "describe the input instead of building maps");
  app.add_flag("--json", c.json, "with --info: print JSON");
  app.add_option("--resolution", c.resolution, "voxel edge in metres")
      ->check(realNumber("a voxel edge from 0.0001 to 100 m", [](double v) { return v >= 1e-4 && v <= 100.0; }));
  app.add_option("--max-range", c.max_range, "cut rays longer than this (metres; < 0: no limit)")
      ->check(realNumber("a finite range in metres (< 0: no limit)"));
  app.add_flag("--free-no-return", c.free_no_return,
               "2D laser scans: a ray without a return clears free space up to half the last valid range, as MRPT's "
               "occupancy grids do (never beyond --max-range)");
  app.add_flag("--graph-global", c.graph_global,
               "OctoMap scan graphs and logs: the nodes' points are already in world coordinates (graph2tree's -g)");
  app.add_option("--threads", c.threads, "worker threads (0: all)")->check(CLI::Range(0, 1024));
  app.add_option("--map", c.map, "map behind .pcd/.ply/.png/.html")->check(CLI::IsMember({"voxel", "octree", "points"}));
  app.add_flag("--octomap-exact", c.octomap_exact, "build .bt/.ot exactly as OctoMap's insertPointCloud would");
  app.add_flag("--octomap-discretize", c.octomap_discretize,
               "with --octomap-exact: as insertPointCloud(discretize = true), graph2tree's -discretize (one ray per "
               "distinct end voxel, cast to its centre)");
  app.add_flag("--octomap-simple", c.octomap_simple,
               "with --octomap-exact: OctoMap's insertPointCloudRays, ray by ray on one thread (graph2tree's -simple; "
               "no --max-range or --octomap-discretize)");
  app.add_flag("--octomap-compress-ml", c.octomap_compress_ml,
               "with --octomap-exact: maximum-likelihood compression (lossy) after every scan, graph2tree's -compressML");
  app.add_option("--continue", c.continue_from,
                 "start from this map and keep inserting (.vdb: the voxel map exactly; .ot: its log-odds exactly; .bt: as OctoMap reads it)")
      ->check(CLI::ExistingFile);
  app.add_flag("--colour,--color", c.colour, "keep colour: colour octree in .ot, RGB in .pcd/.ply");
  app.add_option("--discretize", c.discretize, "voxel map: one ray per distinct end voxel (true/false)");
  app.add_option("--insertion", c.insertion,
                 "voxel map: ray_casting (a ray per end point) or projective (voxels projected into depth images)")
      ->check(CLI::IsMember({"ray_casting", "projective"}));
  app.add_option("--sensor-model", c.sensor_model, "point: OctoMap's point hits; range: range-uncertainty model")
      ->check(CLI::IsMember({"point", "range"}));
  const auto above_half = realNumber("a probability above 0.5 and below 1", [](double p) { return p > 0.5 && p < 1.0; });
  const auto below_half = realNumber("a probability above 0 and below 0.5", [](double p) { return p > 0.0 && p < 0.5; });
  const auto non_negative = realNumber("a finite number >= 0", [](double v) { return v >= 0; });
  const auto positive = realNumber("a finite number > 0", [](double v) { return v > 0; });
  app.add_option("--prob-hit", c.prob_hit, "occupied update probability")->check(above_half);
  app.add_option("--prob-miss", c.prob_miss, "free update probability")->check(below_half);
  app.add_option("--clamp-min", c.clamp_min, "lower clamping probability")->check(below_half);
  app.add_option("--clamp-max", c.clamp_max, "upper clamping probability")->check(above_half);
  app.add_option("--sigma-a", c.sigma_a, "range model: σ(z) = a + b·z² (metres)")->check(non_negative);
  app.add_option("--sigma-b", c.sigma_b, "range model: σ(z) = a + b·z² (1/metres)")->check(non_negative);
  app.add_option("--sigma-extent", c.sigma_extent, "range model: half-width of the hit band in σ")->check(positive);
  app.add_option("--intrinsics", c.intrinsics, "depth camera fx fy cx cy (pixels)")->expected(4)->check(realNumber("a finite number"));
  app.add_option("--depth-factor", c.depth_factor, "TUM: depth image units per metre")->check(positive);
  app.add_option("--max-gap", c.max_gap, "longest gap between poses to interpolate across (seconds)")->check(positive);
  app.add_option("--first", c.first, "first frame to use (0-based)");
  app.add_option("--count", c.count, "number of frames to use (0: all)");
  app.add_option("--every", c.every, "use every N-th frame")
      ->check(realNumber("a whole number >= 1", [](double n) { return n >= 1 && n == std::floor(n); }));
  app.add_option("--bbox", c.bbox, "keep end points inside xmin ymin zmin xmax ymax zmax (world, metres)")
      ->expected(6)
      ->check(realNumber("a finite coordinate"));
  app.add_option("--pcd-encoding", c.pcd_encoding, "ascii | binary | binary_compressed")
      ->check(CLI::IsMember({"ascii", "binary", "binary_compressed"}));
  app.add_option("--ply-encoding", c.ply_encoding, "ascii | binary")->check(CLI::IsMember({"ascii", "binary"}));
  app.add_option("--stats", c.stats, "write the run's statistics and effective configuration as JSON");
  app.add_flag("-q,--quiet", c.quiet, "no progress and no summary");
  std::string config_file;
  std::vector<std::string> sets;
  app.add_option("--config", config_file, "JSON file of options (keys are long option names)");
  app.add_option("--set", sets, "set one option as key=value")->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  try {
    std::vector<std::string> args = presetArgs(argc, argv);
    for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
    std::reverse(args.begin(), args.end());  // CLI11 takes a vector in reverse order
    app.parse(args);
    if (c.outputs.empty() && !c.info) throw CLI::RequiredError("-o (an output) or --info");
    for (const auto& out : c.outputs) {
      const auto dot = out.rfind('.');
      const std::string ext = dot == std::string::npos ? "" : out.substr(dot);
      if (ext != ".bt" && ext != ".ot" && ext != ".vdb" && ext != ".pcd" && ext != ".ply" && ext != ".png" && ext != ".html" &&
          ext != ".mapset") {
        throw CLI::ValidationError("-o", "'" + out + "': unknown extension (use .bt .ot .vdb .pcd .ply .png .html .mapset)");
      }
    }
    if (!(c.clamp_min < c.clamp_max)) throw CLI::ValidationError("--clamp-min", "must be below --clamp-max");
    if (c.bbox.size() == 6 && !(c.bbox[0] < c.bbox[3] && c.bbox[1] < c.bbox[4] && c.bbox[2] < c.bbox[5])) {
      throw CLI::ValidationError("--bbox", "each minimum must be below its maximum (xmin ymin zmin xmax ymax zmax)");
    }
    if (c.octomap_discretize && !c.octomap_exact) throw CLI::ValidationError("--octomap-discretize", "needs --octomap-exact");
    if (c.octomap_compress_ml && (!c.octomap_exact || c.colour)) {
      throw CLI::ValidationError("--octomap-compress-ml", "needs --octomap-exact (and no --colour)");
    }
    if (c.octomap_simple && (!c.octomap_exact || c.colour || c.octomap_discretize || c.max_range >= 0 || c.free_no_return)) {
      throw CLI::ValidationError("--octomap-simple", "needs --octomap-exact, and OctoMap's insertPointCloudRays has no --colour, "
                                                     "--octomap-discretize, --max-range or --free-no-return");
    }
    if (c.octomap_exact && app.count("--discretize") > 0) {
      throw CLI::ValidationError("--discretize", "is the voxel map's; with --octomap-exact, --octomap-discretize is OctoMap's discretize = true");
    }
    if (plan && c.tiling.groups == 0) c.tiling.groups = 1;
  } catch (const CLI::ParseError& e) {
    exit_code = app.exit(e) == 0 ? 0 : 2;
    return std::nullopt;
  }
  return c;
}

}  // namespace rangemap::app
