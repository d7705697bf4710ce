#include "Config.h"

namespace rangemap::app {

nlohmann::json MapBuildConfig::toJson() const {
  return {{"input", input},
          {"format", format},
          {"poses", poses},
          {"outputs", outputs},
          {"continue", continue_from},
          {"resolution", resolution},
          {"max-range", max_range},
          {"free-no-return", free_no_return},
          {"threads", threads},
          {"map", map},
          {"octomap-exact", octomap_exact},
          {"colour", colour},
          {"discretize", discretize},
          {"insertion", insertion},
          {"sensor-model", sensor_model},
          {"prob-hit", prob_hit},
          {"prob-miss", prob_miss},
          {"clamp-min", clamp_min},
          {"clamp-max", clamp_max},
          {"sigma-a", sigma_a},
          {"sigma-b", sigma_b},
          {"sigma-extent", sigma_extent},
          {"intrinsics", intrinsics},
          {"depth-factor", depth_factor},
          {"max-gap", max_gap},
          {"first", first},
          {"count", count},
          {"every", every},
          {"bbox", bbox},
          {"pcd-encoding", pcd_encoding},
          {"ply-encoding", ply_encoding}};
}

}  // namespace rangemap::app
