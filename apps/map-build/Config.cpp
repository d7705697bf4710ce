#include "Config.h"

#include <stdexcept>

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
          {"graph-global", graph_global},
          {"threads", threads},
          {"map", map},
          {"octomap-exact", octomap_exact},
          {"octomap-discretize", octomap_discretize},
          {"octomap-compress-ml", octomap_compress_ml},
          {"octomap-simple", octomap_simple},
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

MapBuildConfig MapBuildConfig::fromJson(const nlohmann::json& j) {
  MapBuildConfig c;
  auto get = [&](const char* key, auto& field) {
    if (!j.contains(key)) throw std::invalid_argument(std::string("configuration without '") + key + "'");
    try {
      j.at(key).get_to(field);
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument(std::string("configuration key '") + key + "': " + e.what());
    }
  };
  get("input", c.input), get("format", c.format), get("poses", c.poses), get("outputs", c.outputs);
  get("continue", c.continue_from), get("resolution", c.resolution), get("max-range", c.max_range);
  get("free-no-return", c.free_no_return), get("graph-global", c.graph_global), get("threads", c.threads);
  get("map", c.map);
  get("octomap-exact", c.octomap_exact), get("octomap-discretize", c.octomap_discretize), get("colour", c.colour);
  get("discretize", c.discretize);
  // Absent in plans of earlier versions (and tiled builds refuse both).
  if (j.contains("octomap-compress-ml")) get("octomap-compress-ml", c.octomap_compress_ml);
  if (j.contains("octomap-simple")) get("octomap-simple", c.octomap_simple);
  get("insertion", c.insertion), get("sensor-model", c.sensor_model), get("prob-hit", c.prob_hit);
  get("prob-miss", c.prob_miss), get("clamp-min", c.clamp_min), get("clamp-max", c.clamp_max);
  get("sigma-a", c.sigma_a), get("sigma-b", c.sigma_b), get("sigma-extent", c.sigma_extent);
  get("intrinsics", c.intrinsics), get("depth-factor", c.depth_factor), get("max-gap", c.max_gap);
  get("first", c.first), get("count", c.count), get("every", c.every), get("bbox", c.bbox);
  get("pcd-encoding", c.pcd_encoding), get("ply-encoding", c.ply_encoding);
  return c;
}

}  // namespace rangemap::app
