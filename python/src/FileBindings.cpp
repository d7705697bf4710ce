#include "Arrays.h"
#include "Bindings.h"
#include "MapMethods.h"

#include <rangemap/maps/VoxelCloud.h>
#include <rangemap/maps/io/HtmlView.h>
#include <rangemap/maps/io/OctreeFiles.h>
#include <rangemap/maps/io/OctreeMapSet.h>
#include <rangemap/maps/io/PcdFile.h>
#include <rangemap/maps/io/PlyFile.h>
#include <rangemap/maps/io/PreviewPng.h>
#include <rangemap/maps/io/VdbFile.h>

#include <fstream>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cstring>

namespace rangemap::python {
namespace {

MapCloud cloudOfArrays(const py::object& points_like, const py::object& colours, const Eigen::Vector3d& origin) {
  const py::array points = asArray(points_like, "MapCloud points");
  const std::size_t n = rowsOfPoints(points, "MapCloud points");
  const CArray<float> p = CArray<float>::ensure(points);
  MapCloud cloud;
  cloud.origin = origin;
  cloud.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) cloud.points.emplace_back(p.data()[3 * i], p.data()[3 * i + 1], p.data()[3 * i + 2]);
  if (!colours.is_none()) {
    const CArray<std::uint8_t> c = coloursOf(asArray(colours, "MapCloud colours"), n, "MapCloud colours");
    cloud.colours.resize(n);
    std::memcpy(cloud.colours.data(), c.data(), 3 * n);
  }
  return cloud;
}

template <class Map, class F>
bool ifMap(const py::object& o, F&& f) {
  if (!py::isinstance<GuardedMap<Map>>(o)) return false;
  const auto& g = o.cast<const GuardedMap<Map>&>();
  reading(g, [&](const Map& map) { f(map); });
  return true;
}

/// The 3D view of an occupancy map (VoxelMap, OccupancyOctree, ColourOctree).
io::MapView viewOf(const py::object& source) {
  io::MapView view;
  const auto take = [&](const auto& map) { view = io::mapViewOf(map); };
  if (ifMap<VoxelMap>(source, take) || ifMap<OccupancyOctree>(source, take) || ifMap<ColourOctree>(source, take)) return view;
  throw py::type_error("expected a VoxelMap, OccupancyOctree or ColourOctree");
}

void writeHtml(const py::object& map, const std::string& path, const std::vector<Eigen::Vector3d>& trajectory,
               const std::vector<std::pair<std::string, std::string>>& statistics, std::size_t voxel_budget) {
  io::MapView view = viewOf(map);
  view.trajectory = trajectory;
  view.statistics = statistics;
  io::HtmlViewOptions options;
  options.voxel_budget = voxel_budget;
  py::gil_scoped_release unlocked;
  io::writeHtmlView(view, path, options);
}

/// A cloud to export: a MapCloud as is, a map's occupied voxel centres, a point-cloud map's points.
MapCloud cloudOf(const py::object& source) {
  if (py::isinstance<MapCloud>(source)) return source.cast<MapCloud>();
  MapCloud cloud;
  const auto centres = [&](const auto& map) { cloud = occupiedVoxelCentres(map); };
  if (ifMap<VoxelMap>(source, centres) || ifMap<OccupancyOctree>(source, centres) || ifMap<ColourOctree>(source, centres) ||
      ifMap<PointCloudMap>(source, [&](const PointCloudMap& map) { cloud = asMapCloud(map); })) {
    return cloud;
  }
  throw py::type_error("expected a MapCloud, VoxelMap, OccupancyOctree, ColourOctree or PointCloudMap");
}

void bindMapCloud(py::module_& io) {
  py::class_<MapCloud>(io, "MapCloud",
                       "A cloud in a map frame, what the exporters write: float points, optional colours, the frame's "
                       "double-precision origin in the world.")
      .def(py::init(&cloudOfArrays), py::arg("points"), py::arg("colours") = py::none(),
           py::arg("origin") = Eigen::Vector3d::Zero().eval(), "From map-frame points (N×3), colours (uint8 N×3) and the origin.")
      .def_property_readonly(
          "points", [](const MapCloud& c) { return arrayOfVectors<float>(c.points); }, "Map-frame points (float32 N×3).")
      .def_property_readonly(
          "colours",
          [](const MapCloud& c) { return arrayOfColours(c.colours); },
          "Colours (uint8 N×3, R G B), or empty.")
      .def_readonly("origin", &MapCloud::origin, "Where the map frame sits in the world.")
      .def(
          "worldPoints",
          [](const MapCloud& c) {
            auto out = newArray<double>({static_cast<py::ssize_t>(c.points.size()), 3});
            for (std::size_t i = 0; i < c.points.size(); ++i) Eigen::Map<Eigen::Vector3d>(out.mutable_data(py::ssize_t(i), 0)) = c.worldPointInDouble(i);
            return out;
          },
          "World-frame points in double precision (float64 N×3).")
      .def("__len__", [](const MapCloud& c) { return c.points.size(); }, "The number of points.");
  io.def("occupiedVoxelCentres", &cloudOf, py::arg("map"),
         "The centres of every occupied voxel at the finest resolution (pruned leaves expanded), with colours where the map "
         "has them; for a PointCloudMap, its points.");
}

template <class Map>
void writeOctreeFile(const py::object& map, const std::string& path, bool ot) {
  const auto& g = map.cast<const GuardedMap<Map>&>();
  reading(g, [&](const Map& m) { ot ? io::writeOt(m, path) : io::writeBt(m, path); });
}

void writeOctree(const py::object& map, const std::string& path, bool ot) {
  if (py::isinstance<GuardedMap<VoxelMap>>(map)) return writeOctreeFile<VoxelMap>(map, path, ot);
  if (py::isinstance<GuardedMap<OccupancyOctree>>(map)) return writeOctreeFile<OccupancyOctree>(map, path, ot);
  if (py::isinstance<GuardedMap<ColourOctree>>(map)) return writeOctreeFile<ColourOctree>(map, path, ot);
  throw py::type_error("expected a VoxelMap, OccupancyOctree or ColourOctree");
}

void bindWriters(py::module_& io) {
  py::enum_<io::PcdEncoding>(io, "PcdEncoding", "PCD DATA encodings.")
      .value("ascii", io::PcdEncoding::ascii)
      .value("binary", io::PcdEncoding::binary)
      .value("binary_compressed", io::PcdEncoding::binary_compressed);
  py::enum_<io::PlyEncoding>(io, "PlyEncoding", "PLY encodings.")
      .value("ascii", io::PlyEncoding::ascii)
      .value("binary_little_endian", io::PlyEncoding::binary_little_endian);
  io.def(
      "writeBt", [](const py::object& map, const std::string& path) { writeOctree(map, path, false); }, py::arg("map"), py::arg("path"),
      "OctoMap's binary .bt (maximum-likelihood tree), atomically; a VoxelMap gives the bytes of its OctoMap tree.");
  io.def(
      "writeOt", [](const py::object& map, const std::string& path) { writeOctree(map, path, true); }, py::arg("map"), py::arg("path"),
      "OctoMap's full .ot (log-odds per node; colours for a ColourOctree), atomically.");
  io.def(
      "writePcd",
      [](const py::object& source, const std::string& path, io::PcdEncoding encoding) {
        const MapCloud cloud = cloudOf(source);
        py::gil_scoped_release unlocked;
        io::writePcd(cloud, path, encoding);
      },
      py::arg("cloud"), py::arg("path"), py::arg("encoding") = io::PcdEncoding::binary,
      "PCD v0.7 as PCL writes it (x y z [rgb], world coordinates), atomically: a MapCloud, or a map's occupied voxel centres.");
  io.def(
      "writePly",
      [](const py::object& source, const std::string& path, io::PlyEncoding encoding) {
        const MapCloud cloud = cloudOf(source);
        py::gil_scoped_release unlocked;
        io::writePly(cloud, path, encoding);
      },
      py::arg("cloud"), py::arg("path"), py::arg("encoding") = io::PlyEncoding::binary_little_endian,
      "PLY 1.0 (x y z [red green blue], world coordinates), atomically.");
  io.def(
      "writeTopViewPng",
      [](const py::object& source, double resolution, const std::string& path) {
        const MapCloud cloud = cloudOf(source);
        py::gil_scoped_release unlocked;
        io::writeTopViewPng(cloud, resolution, path);
      },
      py::arg("cloud"), py::arg("resolution"), py::arg("path"),
      "A top-view PNG of the occupied voxels, coloured by height, with a legend and a scale bar, atomically.");
}

void writeVdbOf(const py::object& map, const std::string& path) {
  if (!py::isinstance<GuardedMap<VoxelMap>>(map)) throw py::type_error(".vdb holds a VoxelMap");
  reading(map.cast<const GuardedMap<VoxelMap>&>(), [&](const VoxelMap& m) { io::writeVdb(m, path); });
}

/// io.write (by extension) and io.writeHtmlView.
void bindWriteByExtension(py::module_& io) {
  io.def(
      "write",
      [](const py::object& map, const std::string& path) {
        const std::size_t dot = path.rfind('.');
        const std::string ext = dot == std::string::npos ? "" : path.substr(dot);
        if (ext == ".bt" || ext == ".ot") return writeOctree(map, path, ext == ".ot");
        if (ext == ".vdb") return writeVdbOf(map, path);
        if (ext == ".mapset") {
          if (!py::isinstance<GuardedMap<VoxelMap>>(map)) throw py::type_error("a map set is written from a VoxelMap");
          return reading(map.cast<const GuardedMap<VoxelMap>&>(), [&](const VoxelMap& m) { io::writeOctreeMapSet(m, path); });
        }
        if (ext == ".html") return writeHtml(map, path, {}, {}, io::HtmlViewOptions{}.voxel_budget);
        const MapCloud cloud = cloudOf(map);
        const double resolution = ext == ".png" ? map.attr("resolution").cast<double>() : 0.0;
        py::gil_scoped_release unlocked;
        if (ext == ".pcd") return io::writePcd(cloud, path);
        if (ext == ".ply") return io::writePly(cloud, path);
        if (ext == ".png") return io::writeTopViewPng(cloud, resolution, path);
        throw std::invalid_argument(path + ": unknown map format '" + ext + "' (expected .bt, .ot, .vdb, .pcd, .ply, .png or .html)");
      },
      py::arg("map"), py::arg("path"),
      "Writes a map in the format its path's extension names (.bt, .ot, .vdb, .pcd, .ply, .png, .html, .mapset), as map-build "
      "does, "
      "atomically.");
  io.def("writeVdb", &writeVdbOf, py::arg("map"), py::arg("path"),
         "A VoxelMap as OpenVDB's .vdb, losslessly (grids log_odds, hit_count, colour; origin in the transform; options as "
         "metadata), atomically. OpenVDB's own pyopenvdb reads it.");
  io.def("writeHtmlView", &writeHtml, py::arg("map"), py::arg("path"), py::arg("trajectory") = std::vector<Eigen::Vector3d>{},
         py::arg("statistics") = std::vector<std::pair<std::string, std::string>>{}, py::arg("voxel_budget") = io::HtmlViewOptions{}.voxel_budget,
         "A self-contained HTML 3D view of an occupancy map (three.js embedded; opens from disk): occupied cells as cubes, "
         "a free-space slice, the trajectory (world positions, N×3) and (label, value) statistics.");
}

template <class Map, class Read>
std::shared_ptr<GuardedMap<Map>> readMap(Read read, const std::string& path, const OctreeOptions& options) {
  py::gil_scoped_release unlocked;
  return std::make_shared<GuardedMap<Map>>(std::in_place, [&] { return read(path, options); });
}

void bindMapReaders(py::module_& io) {
  io.def(
      "readBt", [](const std::string& path, const OctreeOptions& options) { return readMap<OccupancyOctree>(&io::readBt, path, options); },
      py::arg("path"), py::arg("options") = OctreeOptions{},
      "Reads OctoMap's .bt (plain or gzip) into an OccupancyOctree as OctoMap's readBinary does (leaves at the clamping "
      "bounds); the resolution from the file, the probabilities from `options`. Checked byte by byte first: a damaged file is "
      "a FileError naming the file and offset.");
  io.def(
      "readOt", [](const std::string& path, const OctreeOptions& options) { return readMap<OccupancyOctree>(&io::readOt, path, options); },
      py::arg("path"), py::arg("options") = OctreeOptions{},
      "Reads an OcTree's .ot: every node's log-odds as written, so insertion continues exactly where the writer stopped.");
  io.def(
      "readColourOt",
      [](const std::string& path, const OctreeOptions& options) { return readMap<ColourOctree>(&io::readColourOt, path, options); },
      py::arg("path"), py::arg("options") = OctreeOptions{}, "Reads a ColorOcTree's .ot (log-odds and colours) into a ColourOctree.");
  io.def(
      "readVdb",
      [](const std::string& path, int threads) {
        py::gil_scoped_release unlocked;
        return std::make_shared<GuardedMap<VoxelMap>>(io::readVdb(path, threads));
      },
      py::arg("path"), py::arg("threads") = 0,
      "Reads a .vdb that writeVdb wrote into the same VoxelMap, bit for bit (voxels, hit counts, colours, origin, options). "
      "OpenVDB's reader runs in a child process: a damaged file is a FileError naming the file, never a crash.");
  io.def(
      "readPcd",
      [](const std::string& path) {
        py::gil_scoped_release unlocked;
        return io::readPcd(path);
      },
      py::arg("path"),
      "Reads a .pcd (ascii, binary, binary_compressed; any fields) as PCL reads it: x y z and a packed rgb as a MapCloud "
      "(UTM-sized coordinates get an origin). A damaged file is a FileError naming the file and offset.");
  io.def(
      "readPcdViewpoint",
      [](const std::string& path) {
        py::gil_scoped_release unlocked;
        return io::readPcdViewpoint(path);
      },
      py::arg("path"),
      "The sensor pose a .pcd's VIEWPOINT gives (tx ty tz qw qx qy qz: PCL's sensor_origin_ and sensor_orientation_) as "
      "a Pose3D, the identity without one; read from the header alone. A malformed VIEWPOINT is a FileError.");
  io.def(
      "readPly",
      [](const std::string& path) {
        py::gil_scoped_release unlocked;
        return io::readPly(path);
      },
      py::arg("path"), "Reads the vertices of a .ply (ascii or binary) as a MapCloud: x y z and red green blue when present.");
}

}  // namespace

void bindFiles(py::module_& io) {
  bindMapCloud(io);
  bindWriters(io);
  bindWriteByExtension(io);
  bindMapReaders(io);
  bindMapSets(io);
}

}  // namespace rangemap::python
