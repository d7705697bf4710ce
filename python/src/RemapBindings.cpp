// Exact re-mapping from Python: RemappableVoxelMap and RemappableOctree, each behind its lock,
// handing out the map as it is as a map object of its own (a copy-on-write snapshot of the voxel
// map, a copy of the octree) for queries and exports.
#include "Bindings.h"
#include "MapMethods.h"

#include <rangemap/integration/RemappableMap.h>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <map>
#include <memory>
#include <string>
#include <utility>

namespace rangemap::python {
namespace {

template <class Map>
using GuardedRemappable = GuardedMap<RemappableMap<Map>>;

std::shared_ptr<GuardedMap<VoxelMap>> currentMap(GuardedRemappable<VoxelMap>& g) {
  // snapshot() marks the blocks shared: a write, though the map's voxels do not change.
  return writing(g, [](RemappableVoxelMap& r) { return std::make_shared<GuardedMap<VoxelMap>>(r.snapshot()); });
}

std::shared_ptr<GuardedMap<OccupancyOctree>> currentMap(GuardedRemappable<OccupancyOctree>& g) {
  return reading(g, [](const RemappableOctree& r) {
    return std::make_shared<GuardedMap<OccupancyOctree>>(std::in_place, [&]() -> OccupancyOctree { return r.map(); });
  });
}

template <class Map>
void bindRemappable(py::module_& m, const char* name, const char* doc, const char* map_doc) {
  using Remappable = RemappableMap<Map>;
  using Options = typename Remappable::Options;
  using Guarded = GuardedRemappable<Map>;
  py::class_<Guarded, std::shared_ptr<Guarded>>(m, name, doc)
      .def(py::init([](const Options& options, const Eigen::Vector3d& origin, const std::string& spill_folder) {
             return std::make_shared<Guarded>(options, origin, InsertObservationOptions{}, spill_folder);
           }),
           py::arg("options") = Options{}, py::arg("map_origin") = Eigen::Vector3d::Zero().eval(), py::arg("spill_folder") = "",
           "An empty map. ValueError for options whose insertion cannot be recorded. With spill_folder, the kept scans' "
           "compressed observations live in files there (read back only to trace a scan again).")
      .def(
          "insert",
          [](Guarded& g, ScanId id, const std::shared_ptr<Observation3DRangeScan>& obs, const Pose3D& robot_pose) {
            return writing(g, [&](Remappable& r) { return r.insert(id, *obs, robot_pose); });
          },
          py::arg("id"), py::arg("obs"), py::arg("robotPose"),
          "Inserts obs at robotPose and keeps it under id, which must be larger than every id so far (ValueError "
          "otherwise): scans replay in id order. Returns whether any voxel changed.")
      .def(
          "updatePoses",
          [](Guarded& g, const std::map<ScanId, Pose3D>& robot_poses) {
            return writing(g, [&](Remappable& r) { return r.updatePoses(robot_poses); });
          },
          py::arg("robotPoses"),
          "Gives the scans these robot poses ({id: Pose3D}; an id not held is an IndexError, before anything "
          "changes) and brings the map to what a fresh build with every kept scan at its pose gives, bit for bit.")
      .def(
          "remove", [](Guarded& g, ScanId id) { return writing(g, [&](Remappable& r) { return r.remove(id); }); }, py::arg("id"),
          "Forgets a scan (IndexError when not held), as if it had never been inserted.")
      .def("map", py::overload_cast<Guarded&>(&currentMap), map_doc)
      .def(
          "scanCount", [](const Guarded& g) { return reading(g, [](const Remappable& r) { return r.scanCount(); }); },
          "The scans kept.")
      .def(
          "robotPose", [](const Guarded& g, ScanId id) { return reading(g, [&](const Remappable& r) { return r.robotPose(id); }); },
          py::arg("id"), "The robot pose a kept scan is inserted at now (IndexError when not held).")
      .def(
          "keptBytes", [](const Guarded& g) { return reading(g, [](const Remappable& r) { return r.keptBytes(); }); },
          "The bytes the kept scans take: compressed observations and update records.");
}

}  // namespace

void bindRemapping(py::module_& m) {
  py::class_<RemapStats>(m, "RemapStats", "What a re-mapping did.")
      .def_readonly("blocks_reset", &RemapStats::blocks_reset, "Blocks of 8×8×8 voxels cleared and rebuilt.")
      .def_readonly("scans_retraced", &RemapStats::scans_retraced, "Scans traced again (the ones whose pose changed).")
      .def_readonly("scans_replayed", &RemapStats::scans_replayed,
                    "Scans whose recorded updates were applied again, into those blocks only.")
      .def_readonly("scans_kept", &RemapStats::scans_kept, "Scans the map holds afterwards.");
  bindRemappable<VoxelMap>(m, "RemappableVoxelMap",
                           "A VoxelMap that keeps its scans (compressed) and the record of their updates, so that pose "
                           "corrections (a loop closure) and removals give exactly the map a fresh build would, "
                           "re-tracing only the scans that moved. Ray-cast insertion only (not projective).",
                           "The map as it is now: a VoxelMap snapshot (copy-on-write: cheap, and unchanged by later "
                           "re-mapping), to query and export.");
  bindRemappable<OccupancyOctree>(m, "RemappableOctree",
                                  "The OctoMap-exact OccupancyOctree keeping its scans, so that pose corrections and "
                                  "removals give exactly the tree a fresh build (and OctoMap's insertPointCloud) would, "
                                  "node for node. OctoMap's sensor model only.",
                                  "The tree as it is now: a copy, to query and export.");
}

}  // namespace rangemap::python
