// rm.io.writeMapSet and rm.io.OctreeMapSet: maps beyond OctoMap's 16-bit keys as one .bt per
// super-tile, read as queries reach them.
#include "Bindings.h"
#include "GuardedMap.h"

#include <rangemap/maps/io/OctreeMapSet.h>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

namespace rangemap::python {

void bindMapSets(py::module_& io) {
  io.def(
      "writeMapSet",
      [](const py::object& map, const std::string& folder) {
        if (!py::isinstance<GuardedMap<VoxelMap>>(map)) throw py::type_error("a map set is written from a VoxelMap");
        reading(map.cast<const GuardedMap<VoxelMap>&>(), [&](const VoxelMap& m) { io::writeOctreeMapSet(m, folder); });
      },
      py::arg("map"), py::arg("folder"),
      "A VoxelMap of any extent as a map set: one OctoMap .bt per super-tile of 2^15 voxels a side (its centre as its map "
      "origin) and index.json, written whole (a temporary folder renamed over the old set).");
  py::class_<io::OctreeMapSet>(io, "OctreeMapSet",
                               "A map set opened for queries: each super-tile's .bt is read when a query first reaches it. Map-frame "
                               "coordinates; queries may come from several threads.")
      .def_static(
          "open",
          [](const std::string& folder, const OctreeOptions& options) {
            py::gil_scoped_release unlocked;
            return io::OctreeMapSet::open(folder, options);
          },
          py::arg("folder"), py::arg("options") = OctreeOptions{}, "Reads the index; a missing or damaged file is a FileError naming it.")
      .def(
          "stateAt",
          [](const io::OctreeMapSet& s, const Eigen::Vector3d& p) {
            py::gil_scoped_release unlocked;
            return s.stateAt(p);
          },
          py::arg("p"), "Occupied, free (the .bt's maximum-likelihood leaves) or unknown.")
      .def(
          "occupancyAt",
          [](const io::OctreeMapSet& s, const Eigen::Vector3d& p) {
            py::gil_scoped_release unlocked;
            return s.occupancyAt(p);
          },
          py::arg("p"), "The leaf's probability as OctoMap reads the .bt, or None where unknown.")
      .def_property_readonly("resolution", &io::OctreeMapSet::resolution, "Voxel edge, metres.")
      .def_property_readonly("superTileCount", &io::OctreeMapSet::superTileCount, "Super-tiles the index lists.")
      .def_property_readonly("loadedCount", &io::OctreeMapSet::loadedCount, "Super-tiles read so far.");
}

}  // namespace rangemap::python
