#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace rangemap::app {

/// How a tiled build runs (map-build plan/tile/merge, --executor): none of it changes the map.
struct TilingConfig {
  std::string executor;  ///< "", local or slurm: empty builds in this process
  int tile_depth = 10;   ///< depth of the tiles in OctoMap's tree (0 the root .. 13)
  int groups = 0;        ///< tile jobs; 0: the workers (local) or 8 (slurm)
  int workers = 0;       ///< local: tile jobs at once; 0: the hardware threads
  std::string plan_dir;  ///< where plan, fragments and logs go; empty: beside the first output
  int max_parallel = 0;  ///< slurm: the array's %K throttle; 0: none
  std::vector<std::string> sbatch;  ///< slurm: options passed to every sbatch as they are
  bool keep_plan = false;  ///< keep the plan folder after a successful run
};

/// Everything map-build was asked to do, after the config file, --set and the command line.
struct MapBuildConfig {
  std::string input;
  std::string format = "auto";  ///< auto | rawlog | simplemap | tum | kitti | graph | scanlog | clouds
  std::string poses;
  std::vector<std::string> outputs;
  std::string continue_from;  ///< --continue: an existing .ot/.bt the octree starts from
  bool info = false;
  bool json = false;

  double resolution = 0.05;
  double max_range = -1.0;
  bool free_no_return = false;  ///< 2D scans' invalid rays as free space (MRPT's grid rule)
  bool graph_global = false;    ///< scan graphs: the nodes' points already in the world frame (graph2tree -g)
  int threads = 0;
  std::string map = "voxel";  ///< the map behind .pcd/.ply/.png: voxel | octree | points
  bool octomap_exact = false; ///< .bt/.ot from OctoMap-identical insertion
  bool octomap_discretize = false;  ///< with octomap_exact: OctoMap's insertPointCloud(discretize = true)
  bool octomap_simple = false;  ///< with octomap_exact: OctoMap's insertPointCloudRays, ray by ray (graph2tree's -simple)
  bool octomap_compress_ml = false;  ///< with octomap_exact: toMaxLikelihood and prune after every scan (graph2tree's -compressML)
  bool colour = false;        ///< colour octree for .ot, colours in .pcd/.ply
  bool discretize = true;     ///< VoxelMap: one ray per distinct end voxel
  std::string insertion = "ray_casting";  ///< VoxelMap: ray_casting | projective

  std::string sensor_model = "point";  ///< point | range
  double prob_hit = 0.7, prob_miss = 0.4, clamp_min = 0.1192, clamp_max = 0.971;
  double sigma_a = 0.0, sigma_b = 0.0;  ///< σ(z) = a + b·z²; both 0: the observation's stdError
  double sigma_extent = 2.0;

  std::vector<double> intrinsics;  ///< fx fy cx cy
  double depth_factor = 5000.0;
  double max_gap = 0.1;
  std::size_t first = 0, count = 0, every = 1;
  std::vector<double> bbox;  ///< xmin ymin zmin xmax ymax zmax
  std::string pcd_encoding = "binary";  ///< ascii | binary | binary_compressed
  std::string ply_encoding = "binary";  ///< ascii | binary
  std::string stats;
  bool quiet = false;

  TilingConfig tiling;

  /// The options that decide the map (every field but `tiling`), keyed by long option name.
  nlohmann::json toJson() const;
  /// The inverse of toJson; throws std::invalid_argument for a missing or mistyped key.
  static MapBuildConfig fromJson(const nlohmann::json& j);
};

}  // namespace rangemap::app
