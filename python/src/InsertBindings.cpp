#include "Arrays.h"
#include "KeywordInit.h"
#include "MapMethods.h"

#include <rangemap/integration/BatchInsert.h>
#include <rangemap/observation/Observation2DRangeScan.h>
#include <rangemap/observation/io/KittiSequence.h>
#include <rangemap/observation/io/TumRgbdFolder.h>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <span>

namespace rangemap::python {
namespace {

using ObservationPtr = std::shared_ptr<Observation3DRangeScan>;

/// What a batch insertion did: the summed statistics and how many frames went in.
struct BatchInsertResult {
  ObservationInsertStats stats;
  std::size_t frames_inserted = 0;
  std::size_t frames_without_pose = 0;  ///< frames of a reader its trajectory could not pose
};

/// World-frame points (float32 read in place, float64 in double precision) as a map-frame scan:
/// p − mapOrigin computed in double and rounded to float once. Non-finite points are dropped
/// and counted, as the integration drops invalid points of observations.
ScanBuildStats scanOfPoints(const py::array& points, const Eigen::Vector3d& sensor_origin, const py::object& colours,
                            const py::object& sigmas, const Eigen::Vector3d& map_origin, Scan& scan) {
  const std::size_t n = rowsOfPoints(points, "insertPointCloud points");
  if (!sensor_origin.allFinite()) throw py::value_error("insertPointCloud: the sensor origin must be finite");
  const bool single = points.dtype().is(py::dtype::of<float>());
  const CArray<float> p32 = single ? CArray<float>::ensure(points) : CArray<float>();
  const CArray<double> p64 = single ? CArray<double>() : CArray<double>::ensure(points);
  const CArray<std::uint8_t> rgb = colours.is_none() ? CArray<std::uint8_t>() : coloursOf(asArray(colours, "colours"), n, "colours");
  const CArray<float> sigma = sigmas.is_none() ? CArray<float>() : CArray<float>::ensure(sigmas);
  if (!sigmas.is_none() && static_cast<std::size_t>(sigma.size()) != n) throw py::value_error("insertPointCloud: one sigma per point");
  py::gil_scoped_release unlocked;
  scan.clear();
  scan.origin = (sensor_origin - map_origin).cast<float>();
  scan.points.reserve(n);
  ScanBuildStats built;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d w = single ? Eigen::Vector3d(p32.data()[3 * i], p32.data()[3 * i + 1], p32.data()[3 * i + 2])
                                     : Eigen::Vector3d(p64.data()[3 * i], p64.data()[3 * i + 1], p64.data()[3 * i + 2]);
    if (!w.allFinite()) {
      ++built.invalid;
      continue;
    }
    scan.points.push_back((w - map_origin).cast<float>());
    if (rgb.size()) scan.colours.push_back({rgb.data()[3 * i], rgb.data()[3 * i + 1], rgb.data()[3 * i + 2]});
    if (sigma.size()) scan.sigmas.push_back(sigma.data()[i]);
  }
  built.points = scan.size();
  return built;
}

/// A raw cloud as a scan, inserted by `insert` (a member such as Map::insertScan).
template <class Map>
ObservationInsertStats insertCloudBy(bool (Map::*insert)(const Scan&, InsertStats*), const char* what, GuardedMap<Map>& g,
                                     const py::object& points, const Eigen::Vector3d& sensor_origin, const py::object& colours,
                                     const py::object& sigmas) {
  Scan scan;
  ObservationInsertStats stats;
  stats.scan = scanOfPoints(asArray(points, what), sensor_origin, colours, sigmas, g.map.mapOrigin(), scan);
  writing(g, [&](Map& map) { (map.*insert)(scan, &stats.map); });
  return stats;
}

template <class Map>
ObservationInsertStats insertPointCloud(GuardedMap<Map>& g, const py::object& points, const Eigen::Vector3d& sensor_origin,
                                        const py::object& colours, const py::object& sigmas) {
  return insertCloudBy(&Map::insertScan, "insertPointCloud points", g, points, sensor_origin, colours, sigmas);
}

/// OctoMap's insertPointCloudRays (graph2tree's -simple): OccupancyOctree::insertScanRayByRay.
ObservationInsertStats insertPointCloudRays(GuardedMap<OccupancyOctree>& g, const py::object& points, const Eigen::Vector3d& sensor_origin) {
  return insertCloudBy(&OccupancyOctree::insertScanRayByRay, "insertPointCloudRays points", g, points, sensor_origin, py::none(), py::none());
}

template <class Map>
ObservationInsertStats insertObservation(GuardedMap<Map>& g, const ObservationPtr& obs, const std::optional<Pose3D>& robot_pose,
                                         const RangeNoiseModel& noise) {
  ObservationInsertStats stats;
  writing(g, [&](Map& map) { insertObservationInto(map, *obs, robot_pose ? &*robot_pose : nullptr, {noise}, &stats); });
  return stats;
}

template <class Map>
ObservationInsertStats insertPlanarScan(GuardedMap<Map>& g, const Observation2DRangeScan& scan, const std::optional<Pose3D>& robot_pose,
                                        const RangeNoiseModel& noise, const NoReturnRays& no_return) {
  ObservationInsertStats stats;
  writing(g, [&](Map& map) { insertObservationInto(map, scan, robot_pose ? &*robot_pose : nullptr, {noise}, &stats, no_return); });
  return stats;
}

/// Frames of a TUM or KITTI reader posed by `poses`, loaded (PNG decoding, .bin reading) on the
/// batch insertion's worker threads.
template <class Reader>
std::function<std::optional<PosedObservation>()> readerFrames(const Reader& reader, const io::Trajectory& poses, double max_gap,
                                                              BatchInsertResult& result) {
  auto next = std::make_shared<std::size_t>(0);
  return [&reader, &poses, max_gap, &result, next]() -> std::optional<PosedObservation> {
    while (*next < reader.size()) {
      const std::size_t k = (*next)++;
      const auto pose = poses.at(reader.timestamp(k), max_gap);
      if (!pose) {
        ++result.frames_without_pose;
        continue;
      }
      ++result.frames_inserted;
      return PosedObservation{nullptr, *pose, [&reader, k] { return std::shared_ptr<const Observation3DRangeScan>(reader.load(k)); },
                              {}, "frame " + std::to_string(k)};
    }
    return std::nullopt;
  };
}

template <class Reader>
std::optional<io::Trajectory> ownPoses(const Reader& reader) {
  if constexpr (std::is_same_v<Reader, io::TumRgbdFolder>) {
    return reader.groundTruth();
  } else {
    const std::string file = reader.defaultPosesFile();
    if (!std::filesystem::exists(file)) return std::nullopt;
    return reader.lidarPoses(file);
  }
}

template <class Map, class Reader>
BatchInsertResult insertFromReader(GuardedMap<Map>& g, const Reader& reader, const py::object& poses_arg, double max_gap,
                                   const BatchInsertOptions& options) {
  const std::optional<io::Trajectory> poses = poses_arg.is_none() ? ownPoses(reader) : poses_arg.cast<io::Trajectory>();
  if (!poses) throw py::value_error("insertObservations: the reader has no poses of its own; pass robotPoses (a Trajectory)");
  BatchInsertResult result;
  result.stats = writing(g, [&](Map& map) { return insertObservations(map, readerFrames(reader, *poses, max_gap, result), options); });
  return result;
}

/// (observation, pose) pairs from a Python iterable, taken with the GIL held.
template <class Map>
BatchInsertResult insertFromIterable(GuardedMap<Map>& g, const py::iterable& pairs, const BatchInsertOptions& options,
                                     const NoReturnRays& no_return) {
  BatchInsertResult result;
  py::iterator it = py::iter(pairs);
  auto next = [&]() -> std::optional<PosedObservation> {
    py::gil_scoped_acquire locked;
    if (it == py::iterator::sentinel()) return std::nullopt;
    const py::tuple pair = py::reinterpret_borrow<py::tuple>(*it);
    if (pair.size() != 2) throw py::value_error("insertObservations: expected (observation, robotPose) pairs");
    // A planar scan goes in as its 3D scan, as maps take it.
    const ObservationPtr obs = py::isinstance<Observation2DRangeScan>(pair[0])
                                   ? std::make_shared<Observation3DRangeScan>(pair[0].cast<const Observation2DRangeScan&>().toRangeScan3D(no_return))
                                   : pair[0].cast<ObservationPtr>();
    PosedObservation item{obs, pair[1].is_none() ? Pose3D() : pair[1].cast<Pose3D>(), {}, {},
                          "observation " + std::to_string(result.frames_inserted)};
    ++it;
    ++result.frames_inserted;
    return item;
  };
  result.stats = writing(g, [&](Map& map) { return insertObservations(map, std::function<std::optional<PosedObservation>()>(next), options); });
  return result;
}

template <class Map>
BatchInsertResult insertBatch(GuardedMap<Map>& g, const py::object& observations, const py::object& robot_poses, int threads,
                              std::size_t in_flight, double max_gap, const RangeNoiseModel& noise, const NoReturnRays& no_return) {
  BatchInsertOptions options;
  options.threads = threads;
  options.in_flight = in_flight;
  options.insert.noise = noise;
  if (py::isinstance<io::TumRgbdFolder>(observations)) {
    return insertFromReader(g, observations.cast<const io::TumRgbdFolder&>(), robot_poses, max_gap, options);
  }
  if (py::isinstance<io::KittiSequence>(observations)) {
    return insertFromReader(g, observations.cast<const io::KittiSequence&>(), robot_poses, max_gap, options);
  }
  if (robot_poses.is_none()) return insertFromIterable(g, observations, options, no_return);
  const auto given = observations.cast<std::vector<ObservationPtr>>();
  const std::vector<std::shared_ptr<const Observation3DRangeScan>> obs(given.begin(), given.end());
  const auto poses = robot_poses.cast<std::vector<Pose3D>>();
  if (obs.size() != poses.size()) {
    throw py::value_error("insertObservations: " + std::to_string(obs.size()) + " observations but " + std::to_string(poses.size()) + " poses");
  }
  BatchInsertResult result;
  result.stats = writing(g, [&](Map& map) { return insertObservations(map, std::span(obs), std::span(poses), options); });
  result.frames_inserted = obs.size();
  return result;
}

template <class Map>
void addInsertionOf(MapClass<Map>& c) {
  c.def("insertPointCloud", &insertPointCloud<Map>, py::arg("points"), py::arg("sensor_origin"), py::arg("colours") = py::none(),
        py::arg("sigmas") = py::none(),
        "Inserts a raw cloud: world-frame points (N×3 float32, read in place, or float64) seen from sensor_origin, with "
        "optional colours (uint8 N×3) and range σ (float32 N). Non-finite points are dropped and counted (scan.invalid).")
      .def("insertObservation", &insertPlanarScan<Map>, py::arg("obs"), py::arg("robotPose") = py::none(),
           py::arg("noise") = RangeNoiseModel{}, py::arg("no_return") = NoReturnRays{},
           "A planar scan, as obs.toRangeScan3D(no_return): rays without a return dropped, or free rays with "
           "no_return.as_free_space (map-build's --free-no-return).")
      .def("insertObservation", &insertObservation<Map>, py::arg("obs"), py::arg("robotPose") = py::none(),
           py::arg("noise") = RangeNoiseModel{},
           "insertObservationInto(map, obs, robotPose): points reach the map as robotPose ⊕ sensorPose ⊕ p; invalid ones are counted.")
      .def("insertObservations", &insertBatch<Map>, py::arg("observations"), py::arg("robotPoses") = py::none(), py::arg("threads") = 0,
           py::arg("in_flight") = 0, py::arg("max_gap") = 0.1, py::arg("noise") = RangeNoiseModel{},
           py::arg("no_return") = NoReturnRays{},
           "Batch insertion with the GIL released, scans built on `threads` threads and inserted in order (the map is the same "
           "for any thread count). `observations`: a list (with a list of robotPoses), an iterable of (observation, pose) "
           "pairs (a pose of None: the identity; an Observation2DRangeScan goes in as toRangeScan3D(no_return)), or a TumRgbdFolder / KittiSequence, whose frames are then read on the worker threads and posed by "
           "robotPoses (a Trajectory; default: the reader's own ground truth) within max_gap seconds.");
}

}  // namespace

void addInsertion(MapClass<VoxelMap>& c) { addInsertionOf(c); }
void addInsertion(MapClass<OccupancyOctree>& c) {
  addInsertionOf(c);
  c.def("insertPointCloudRays", &insertPointCloudRays, py::arg("points"), py::arg("sensor_origin"),
        "OctoMap's insertPointCloudRays (graph2tree's -simple), by OctoMap on one thread: each ray's voxels updated on "
        "their own, then its end. ValueError for an octree with a max range or discretize (that method has neither).");
}
void addInsertion(MapClass<ColourOctree>& c) { addInsertionOf(c); }
void addInsertion(MapClass<PointCloudMap>& c) { addInsertionOf(c); }

void bindInsertion(py::module_& m) {
  py::class_<BatchInsertResult>(m, "BatchInsertResult", "What insertObservations did.")
      .def_readonly("stats", &BatchInsertResult::stats, "The summed statistics.")
      .def_readonly("frames_inserted", &BatchInsertResult::frames_inserted, "Observations inserted.")
      .def_readonly("frames_without_pose", &BatchInsertResult::frames_without_pose,
                    "Reader frames skipped because the trajectory had no pose within max_gap.")
      .def("__repr__", [](const BatchInsertResult& r) { return fieldsRepr(r, {"frames_inserted", "frames_without_pose", "stats"}); });
  m.def(
      "insertObservationInto",
      [](py::object map, const ObservationPtr& obs, const py::object& robot_pose) {
        return map.attr("insertObservation")(obs, robot_pose);
      },
      py::arg("map"), py::arg("obs"), py::arg("robotPose") = py::none(), "map.insertObservation(obs, robotPose), in the C++ spelling.");
}

}  // namespace rangemap::python
