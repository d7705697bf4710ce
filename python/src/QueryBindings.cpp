#include "Arrays.h"
#include "MapMethods.h"

#include <rangemap/maps/RenderDepth.h>

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <limits>

namespace rangemap::python {
namespace {

/// f(i) for i in [0, n) on `threads` threads (0: all), in chunks: the queries are const and may
/// run concurrently (OccupancyMap.h).
template <class F>
void forEachIndex(std::size_t n, int threads, F&& f) {
  constexpr std::size_t kChunk = 4096;
  if (n <= kChunk || threads == 1) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kChunk), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
    });
  });
}

Eigen::Vector3d rowOf(const double* data, std::size_t i) { return {data[3 * i], data[3 * i + 1], data[3 * i + 2]}; }

template <class Map>
py::object occupancyAt(const GuardedMap<Map>& g, const CArray<double>& points, int threads) {
  const CArray<double>& p = pointsAsDouble(points, "occupancyAt");
  const std::size_t n = rowsOfPoints(p, "occupancyAt");
  if (isSinglePoint(p)) {
    const auto value = reading(g, [&](const Map& map) { return map.occupancyAt(rowOf(p.data(), 0)); });
    return value ? py::cast(*value) : py::none();
  }
  auto out = newArray<double>({py::ssize_t(n)});
  double* dst = out.mutable_data();
  const double* src = p.data();
  reading(g, [&](const Map& map) {
    forEachIndex(n, threads, [&](std::size_t i) {
      dst[i] = map.occupancyAt(rowOf(src, i)).value_or(std::numeric_limits<double>::quiet_NaN());
    });
  });
  return out;
}

template <class Map>
py::object stateAt(const GuardedMap<Map>& g, const CArray<double>& points, int threads) {
  const CArray<double>& p = pointsAsDouble(points, "stateAt");
  const std::size_t n = rowsOfPoints(p, "stateAt");
  if (isSinglePoint(p)) return py::cast(reading(g, [&](const Map& map) { return map.stateAt(rowOf(p.data(), 0)); }));
  auto out = newArray<std::int8_t>({py::ssize_t(n)});
  std::int8_t* dst = out.mutable_data();
  const double* src = p.data();
  reading(g, [&](const Map& map) {
    forEachIndex(n, threads, [&](std::size_t i) { dst[i] = static_cast<std::int8_t>(map.stateAt(rowOf(src, i))); });
  });
  return out;
}

template <class Map>
py::tuple castRays(const GuardedMap<Map>& g, const CArray<double>& origins, const CArray<double>& directions, double max_range, int threads) {
  const CArray<double>&o = pointsAsDouble(origins, "castRays origins"), &d = pointsAsDouble(directions, "castRays directions");
  const std::size_t n = rowsOfPoints(d, "castRays directions"), n_origins = rowsOfPoints(o, "castRays origins");
  if (n_origins != 1 && n_origins != n) throw py::value_error("castRays: one origin, or one per direction");
  auto hits = newArray<double>({py::ssize_t(n), 3});
  auto found = newArray<bool>({py::ssize_t(n)});
  double* hit = hits.mutable_data();
  bool* ok = found.mutable_data();
  reading(g, [&](const Map& map) {
    forEachIndex(n, threads, [&](std::size_t i) {
      const auto end = map.castRay(rowOf(o.data(), n_origins == 1 ? 0 : i), rowOf(d.data(), i), max_range);
      ok[i] = end.has_value();
      Eigen::Map<Eigen::Vector3d>(hit + 3 * i) = end.value_or(Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
    });
  });
  return py::make_tuple(hits, found);
}

template <class Map>
std::vector<OccupiedCell> cellsInBox(const GuardedMap<Map>& g, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::vector<OccupiedCell> cells;
  reading(g, [&](const Map& map) { map.forEachOccupiedInBox(Eigen::AlignedBox3d(lo, hi), [&](const OccupiedCell& c) { cells.push_back(c); }); });
  return cells;
}

template <class Map>
py::dict occupiedInBox(const GuardedMap<Map>& g, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const std::vector<OccupiedCell> cells = cellsInBox(g, lo, hi);
  const auto n = static_cast<py::ssize_t>(cells.size());
  auto centres = newArray<double>({n, 3});
  auto edges = newArray<double>({n});
  auto probabilities = newArray<double>({n});
  for (py::ssize_t i = 0; i < n; ++i) {
    const OccupiedCell& c = cells[std::size_t(i)];
    Eigen::Map<Eigen::Vector3d>(centres.mutable_data(i, 0)) = c.centre_m;
    *edges.mutable_data(i) = c.edge_m;
    *probabilities.mutable_data(i) = c.probability;
  }
  py::dict d;
  d["centre"] = centres, d["edge"] = edges, d["probability"] = probabilities;
  return d;
}

template <class Map>
DepthImage renderDepthOf(const GuardedMap<Map>& g, const TCamera& camera, const Pose3D& T_map_sensor, double max_range, int threads) {
  return reading(g, [&](const Map& map) { return renderDepth(map, camera, T_map_sensor, max_range, threads); });
}

template <class Map>
void addQueriesOf(MapClass<Map>& c) {
  c.def("occupancyAt", &occupancyAt<Map>, py::arg("points"), py::arg("threads") = 0,
        "Occupancy probability of the voxel holding each map-frame point: one 3-vector → float or None (unknown); an N×3 "
        "array → float64 N, NaN where unknown. Large batches run on `threads` threads (0: all).")
      .def("stateAt", &stateAt<Map>, py::arg("points"), py::arg("threads") = 0,
           "Occupancy state of each point: one 3-vector → Occupancy; N×3 → int8 N (0 unknown, 1 free, 2 occupied).")
      .def(
          "castRay",
          [](const GuardedMap<Map>& g, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range) {
            return reading(g, [&](const Map& map) { return map.castRay(origin, direction, max_range); });
          },
          py::arg("origin"), py::arg("direction"), py::arg("max_range") = -1.0,
          "Centre of the first occupied voxel along the ray (unknown voxels passed through), or None; max_range ≤ 0: no limit.")
      .def("castRays", &castRays<Map>, py::arg("origins"), py::arg("directions"), py::arg("max_range") = -1.0, py::arg("threads") = 0,
           "castRay for a batch: origins (one 3-vector or N×3) and directions (N×3) → (hits float64 N×3, NaN where none; "
           "found bool N).")
      .def("occupiedInBox", &occupiedInBox<Map>, py::arg("min"), py::arg("max"),
           "Every occupied voxel or pruned leaf overlapping the box, as arrays: centre (N×3), edge (N), probability (N).")
      .def(
          "forEachOccupiedInBox",
          [](const GuardedMap<Map>& g, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
             const std::function<void(const Eigen::Vector3d&, double, double)>& visit) {
            for (const OccupiedCell& cell : cellsInBox(g, lo, hi)) visit(cell.centre_m, cell.edge_m, cell.probability);
          },
          py::arg("min"), py::arg("max"), py::arg("visit"),
          "Calls visit(centre, edge, probability) for every occupied voxel or leaf overlapping the box (occupiedInBox is faster).")
      .def("renderDepth", &renderDepthOf<Map>, py::arg("camera"), py::arg("sensor_pose"), py::arg("max_range") = -1.0,
           py::arg("threads") = 0,
           "The depth image (float32 nrows×ncols, metres along the sensor's +X) a pinhole camera at sensor_pose (map frame; "
           "+X forward, +Y left, +Z up, as observations' sensor frames) sees of the map: per pixel, where its ray enters "
           "the first occupied voxel; 0 where none lies within max_range along the ray (≤ 0: anywhere). The camera's "
           "plumb-bob distortion is honoured; rows run on `threads` threads (0: all). ValueError for a camera that "
           "cannot project.");
}

}  // namespace

void addQueries(MapClass<VoxelMap>& c) { addQueriesOf(c); }
void addQueries(MapClass<OccupancyOctree>& c) { addQueriesOf(c); }
void addQueries(MapClass<ColourOctree>& c) { addQueriesOf(c); }

}  // namespace rangemap::python
