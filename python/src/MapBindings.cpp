#include "Arrays.h"
#include "Bindings.h"
#include "MapMethods.h"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cstring>

namespace rangemap::python {
namespace {

template <class Map>
using Guarded = GuardedMap<Map>;

/// Constructor, options, resolution and origin: what every map class has.
template <class Map, class Options>
void addCommon(MapClass<Map>& c, const char* options_doc) {
  c.def(py::init([](const Options& options, const Eigen::Vector3d& origin) { return std::make_shared<Guarded<Map>>(options, origin); }),
        py::arg("options") = Options{}, py::arg("map_origin") = Eigen::Vector3d::Zero().eval(), options_doc)
      .def_property_readonly(
          "options", [](const Guarded<Map>& g) { return g.map.options(); }, "The map's options (a copy).")
      .def_property_readonly(
          "mapOrigin", [](const Guarded<Map>& g) { return g.map.mapOrigin(); },
          "Where the map frame sits in the world (double precision).");
}

/// A Python method calling a const method of the map under the read lock.
template <class Map, class R>
auto underReadLock(R (Map::*method)() const) {
  return [method](const Guarded<Map>& g) { return reading(g, [&](const Map& map) { return (map.*method)(); }); };
}

template <class Map>
void addResolution(MapClass<Map>& c) {
  c.def_property_readonly(
      "resolution", [](const Guarded<Map>& g) { return g.map.resolution(); }, "The voxel edge (metres).");
}

py::dict knownVoxels(const GuardedMap<VoxelMap>& g) {
  std::vector<std::pair<VoxelIndex, Voxel>> all;
  std::vector<bool> occupied_flags;
  reading(g, [&](const VoxelMap& map) {
    all.reserve(map.knownVoxelCount());
    map.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) {
      all.emplace_back(i, v);
      occupied_flags.push_back(map.isOccupied(v));
    });
  });
  const auto n = static_cast<py::ssize_t>(all.size());
  auto index = newArray<std::int32_t>({n, 3});
  auto log_odds = newArray<float>({n});
  auto hits = newArray<std::uint16_t>({n});
  auto occupied = newArray<bool>({n});
  for (py::ssize_t k = 0; k < n; ++k) {
    const auto& [i, v] = all[std::size_t(k)];
    std::memcpy(index.mutable_data(k, 0), i.data(), 3 * sizeof(std::int32_t));
    *log_odds.mutable_data(k) = v.log_odds;
    *hits.mutable_data(k) = v.hit_count;
    *occupied.mutable_data(k) = occupied_flags[std::size_t(k)];
  }
  py::dict d;
  d["index"] = index, d["log_odds"] = log_odds, d["hit_count"] = hits, d["occupied"] = occupied;
  return d;
}

void bindVoxelMap(py::module_& m) {
  MapClass<VoxelMap> c(m, "VoxelMap",
                       "rangemap's sparse voxel grid (8×8×8 blocks, float log-odds, hit counts, optional colour): the fast "
                       "path for large scans and LiDAR. Follows OctoMap's insertion contract with discretised end points by "
                       "default. Every method holds a lock: queries run together, insertions alone.");
  addCommon<VoxelMap, VoxelMapOptions>(c, "An empty voxel map.");
  addResolution(c);
  c.def("knownVoxelCount", underReadLock(&VoxelMap::knownVoxelCount), "Voxels observed at least once.")
      .def("blockCount", underReadLock(&VoxelMap::blockCount), "Allocated 8×8×8 blocks.")
      .def("memoryUsage", underReadLock(&VoxelMap::memoryUsage), "Bytes held by the map.")
      .def(
          "knownVoxels",
          &knownVoxels,
          "Every known voxel as arrays: index (int32 N×3), log_odds (float32), hit_count (uint16), occupied (bool).")
      .def(
          "indexOf", [](const Guarded<VoxelMap>& g, const Eigen::Vector3d& p) { return g.map.indexOf(p); }, py::arg("point"),
          "The integer index of the voxel holding a map-frame point (None beyond the addressable range).")
      .def(
          "centreOf", [](const Guarded<VoxelMap>& g, const VoxelIndex& i) { return g.map.centreOf(i); }, py::arg("index"),
          "The map-frame centre of a voxel index.")
      .def(
          "colourOf",
          [](const Guarded<VoxelMap>& g, const VoxelIndex& i) -> py::object {
            return colourTuple(reading(g, [&](const VoxelMap& map) { return map.colourOf(i); }));
          },
          py::arg("index"), "The (r, g, b) running mean colour of a known voxel, or None.")
      .def(
          "snapshot",
          // A write: the map marks its blocks shared, so that its next insertion copies them first.
          [](Guarded<VoxelMap>& g) { return writing(g, [](VoxelMap& map) { return std::make_shared<Guarded<VoxelMap>>(map.snapshot()); }); },
          "The map as it is now, as a VoxelMap of its own: cheap (the blocks are shared until either map changes one) "
          "and behind its own lock, so queries of it never wait for insertions into this map, which it never sees.");
  addQueries(c);
  addInsertion(c);
}

template <class Octree>
void addOctreeCounts(MapClass<Octree>& c) {
  c.def("leafCount", [](const Guarded<Octree>& g) { return reading(g, [](const Octree& map) { return map.octree().getNumLeafNodes(); }); },
        "Leaves of the (pruned) tree.")
      .def("nodeCount", [](const Guarded<Octree>& g) { return reading(g, [](const Octree& map) { return map.octree().size(); }); },
           "Nodes of the tree.")
      .def("memoryUsage", [](const Guarded<Octree>& g) { return reading(g, [](const Octree& map) { return map.octree().memoryUsage(); }); },
           "OctoMap's memoryUsage() (bytes).");
}

void bindOctrees(py::module_& m) {
  MapClass<OccupancyOctree> c(m, "OccupancyOctree",
                              "An OctoMap occupancy octree filled exactly as octomap::OcTree::insertPointCloud fills it (same "
                              "leaves, same log-odds), faster and in parallel.");
  addCommon<OccupancyOctree, OctreeOptions>(c, "An empty octree.");
  addResolution(c);
  addOctreeCounts(c);
  c.def("toMaxLikelihood", [](Guarded<OccupancyOctree>& g) { writing(g, [](OccupancyOctree& map) { map.toMaxLikelihood(); }); },
        "OctoMap's lossy compression: every node's log-odds to the clamping bound of its state, then pruned "
        "(graph2tree's -compressML does this after every scan).");
  addQueries(c);
  addInsertion(c);

  MapClass<ColourOctree> cc(m, "ColourOctree",
                            "An OctoMap colour octree (octomap::ColorOcTree): OccupancyOctree's occupancy plus OctoMap's colour "
                            "blending of each scan's mean colour per occupied voxel.");
  addCommon<ColourOctree, OctreeOptions>(cc, "An empty colour octree.");
  addResolution(cc);
  addOctreeCounts(cc);
  cc.def(
      "colourAt",
      [](const Guarded<ColourOctree>& g, const Eigen::Vector3d& p) -> py::object {
        return colourTuple(reading(g, [&](const ColourOctree& map) { return map.colourAt(p); }));
      },
      py::arg("point"), "The (r, g, b) colour of the voxel at a map-frame point, or None.");
  addQueries(cc);
  addInsertion(cc);
}

void bindPointCloudMap(py::module_& m) {
  MapClass<PointCloudMap> c(m, "PointCloudMap", "A point-cloud map with MRPT's CSimplePointsMap insertion semantics.");
  addCommon<PointCloudMap, PointCloudMapOptions>(c, "An empty point-cloud map.");
  c.def(
       "points",
       [](const Guarded<PointCloudMap>& g) {
         return arrayOfVectors<float>(reading(g, [](const PointCloudMap& map) { return map.points(); }));
       },
       "The points in the map frame (float32 N×3; a copy).")
      .def(
          "colours",
          [](const Guarded<PointCloudMap>& g) { return arrayOfColours(reading(g, [](const PointCloudMap& map) { return map.colours(); })); },
          "The colour of each point (uint8 N×3), empty unless options.colour.")
      .def("size", underReadLock(&PointCloudMap::size), "The number of points.")
      .def("__len__", underReadLock(&PointCloudMap::size), "The number of points.")
      .def(
          "voxelDownsample", [](Guarded<PointCloudMap>& g, double leaf) { writing(g, [&](PointCloudMap& map) { map.voxelDownsample(leaf); }); },
          py::arg("leaf"), "Replaces the cloud by the centroid of each cubic cell of edge `leaf` (pcl::VoxelGrid).")
      .def("clear", [](Guarded<PointCloudMap>& g) { writing(g, [](PointCloudMap& map) { map.clear(); }); }, "Removes every point.");
  addInsertion(c);
}

}  // namespace

void bindMaps(py::module_& m) {
  bindVoxelMap(m);
  bindOctrees(m);
  bindPointCloudMap(m);
}

}  // namespace rangemap::python
