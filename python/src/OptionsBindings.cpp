#include "Bindings.h"
#include "KeywordInit.h"

#include <rangemap/integration/InsertObservation.h>
#include <rangemap/maps/OctreeOptions.h>
#include <rangemap/maps/PointCloudMap.h>
#include <rangemap/maps/VoxelMap.h>

namespace rangemap::python {
namespace {

void bindEnums(py::module_& m) {
  py::enum_<SensorModel>(m, "SensorModel", "How an end point updates the map.")
      .value("point_hit", SensorModel::point_hit, "OctoMap's: one hit at the end voxel, one miss per crossed voxel.")
      .value("range_uncertainty", SensorModel::range_uncertainty, "A Gaussian hit band of the range σ (VoxelMap only).");
  py::enum_<Occupancy>(m, "Occupancy", "What a voxel is known to be.")
      .value("unknown", Occupancy::unknown)
      .value("free", Occupancy::free)
      .value("occupied", Occupancy::occupied);
  py::enum_<VoxelInsertion>(m, "VoxelInsertion", "How a VoxelMap takes an observation with an organised depth image.")
      .value("ray_casting", VoxelInsertion::ray_casting, "A ray to every end point.")
      .value("projective", VoxelInsertion::projective, "Every frustum voxel projected into the image.");
  py::enum_<PointFusion>(m, "PointFusion", "How a fused point moves when a new point matches it.")
      .value("pairwise_mean", PointFusion::pairwise_mean, "MRPT's rule: halfway to each new point.")
      .value("count_weighted_mean", PointFusion::count_weighted_mean, "The mean of every point fused into it.");
}

void bindOccupancyOptions(py::module_& m) {
  py::class_<OccupancyOptions>(m, "OccupancyOptions", "Occupancy update parameters, with OctoMap's defaults.")
      .def(keywordInit<OccupancyOptions>(), "Any field as a keyword; OctoMap's defaults otherwise.")
      .def_readwrite("resolution", &OccupancyOptions::resolution, "Voxel edge (metres).")
      .def_readwrite("max_range_m", &OccupancyOptions::max_range_m, "Rays longer than this are cut and free only; < 0: no limit.")
      .def_readwrite("prob_hit", &OccupancyOptions::prob_hit, "Update of an occupied measurement.")
      .def_readwrite("prob_miss", &OccupancyOptions::prob_miss, "Update of a free measurement.")
      .def_readwrite("clamp_min", &OccupancyOptions::clamp_min, "Lower clamping probability.")
      .def_readwrite("clamp_max", &OccupancyOptions::clamp_max, "Upper clamping probability.")
      .def_readwrite("occupancy_threshold", &OccupancyOptions::occupancy_threshold, "p ≥ this is occupied.")
      .def_readwrite("sensor_model", &OccupancyOptions::sensor_model, "The sensor model.")
      .def_readwrite("sigma_extent", &OccupancyOptions::sigma_extent, "range_uncertainty: half-width of the hit band, in σ.")
      .def("validate", &OccupancyOptions::validate, "ValueError naming the first parameter out of range.")
      .def("__repr__", [](const OccupancyOptions& o) {
        return fieldsRepr(o, {"resolution", "max_range_m", "prob_hit", "prob_miss", "clamp_min", "clamp_max", "occupancy_threshold",
                              "sensor_model", "sigma_extent"});
      });
}

void bindMapOptions(py::module_& m) {
  py::class_<OctreeOptions>(m, "OctreeOptions", "Options of the OctoMap octrees (OccupancyOctree, ColourOctree).")
      .def(keywordInit<OctreeOptions>(), "Any field as a keyword.")
      .def_readwrite("occupancy", &OctreeOptions::occupancy, "The occupancy update.")
      .def_readwrite("discretize", &OctreeOptions::discretize, "OctoMap's insertPointCloud discretize=true.")
      .def_readwrite("threads", &OctreeOptions::threads, "Threads an insertion traces rays on; 0: all.")
      .def("__repr__", [](const OctreeOptions& o) { return fieldsRepr(o, {"occupancy", "discretize", "threads"}); });
  py::class_<VoxelMapOptions>(m, "VoxelMapOptions", "A VoxelMap's options: the occupancy update and how scans are inserted.")
      .def(keywordInit<VoxelMapOptions>(), "Any field as a keyword.")
      .def_readwrite("occupancy", &VoxelMapOptions::occupancy, "The occupancy update.")
      .def_readwrite("discretize", &VoxelMapOptions::discretize, "One ray per distinct end voxel, to its centre (default).")
      .def_readwrite("colour", &VoxelMapOptions::colour, "Fuse the scans' colours into occupied voxels.")
      .def_readwrite("threads", &VoxelMapOptions::threads, "Threads an insertion uses; 0: all.")
      .def_readwrite("insertion", &VoxelMapOptions::insertion, "Ray casting or projective insertion of depth images.")
      .def("__repr__", [](const VoxelMapOptions& o) { return fieldsRepr(o, {"occupancy", "discretize", "colour", "threads", "insertion"}); });
  py::class_<PointCloudMapOptions>(m, "PointCloudMapOptions", "PointCloudMap insertion options, MRPT's CSimplePointsMap defaults.")
      .def(keywordInit<PointCloudMapOptions>(), "Any field as a keyword.")
      .def_readwrite("minDistBetweenLaserPoints", &PointCloudMapOptions::minDistBetweenLaserPoints,
                     "Decimation distance (metres; ≤ 0 keeps every point); also the fusion distance.")
      .def_readwrite("fuseWithExisting", &PointCloudMapOptions::fuseWithExisting, "Merge new points with near existing ones.")
      .def_readwrite("fusion", &PointCloudMapOptions::fusion, "The fusion rule.")
      .def_readwrite("isPlanarMap", &PointCloudMapOptions::isPlanarMap, "Reject 3D scans (MRPT's planar-map switch).")
      .def_readwrite("colour", &PointCloudMapOptions::colour, "Keep a colour per point.")
      .def("__repr__", [](const PointCloudMapOptions& o) {
        return fieldsRepr(o, {"minDistBetweenLaserPoints", "fuseWithExisting", "fusion", "isPlanarMap", "colour"});
      });
}

void bindStats(py::module_& m) {
  py::class_<InsertStats>(m, "InsertStats", "What one insertion did to a map.")
      .def(py::init<>(), "All counts zero.")
      .def_readonly("points", &InsertStats::points, "End points offered to the map.")
      .def_readonly("out_of_bounds", &InsertStats::out_of_bounds, "Dropped: outside the map's key range.")
      .def_readonly("clipped", &InsertStats::clipped, "Rays longer than max_range, cut and free only.")
      .def_readonly("free_updates", &InsertStats::free_updates, "Distinct voxels updated as free.")
      .def_readonly("occupied_updates", &InsertStats::occupied_updates, "Distinct voxels updated as occupied.")
      .def("__repr__", [](const InsertStats& s) { return fieldsRepr(s, {"points", "out_of_bounds", "clipped", "free_updates", "occupied_updates"}); });
  py::class_<ScanBuildStats>(m, "ScanBuildStats", "What happened to an observation's points on their way into a scan.")
      .def(py::init<>(), "All counts zero.")
      .def_readonly("points", &ScanBuildStats::points, "Valid points put into the scan.")
      .def_readonly("invalid", &ScanBuildStats::invalid, "Dropped: zero, NaN or inf points or pixels.")
      .def_readonly("projected", &ScanBuildStats::projected, "The range image was projected on the fly.")
      .def("__repr__", [](const ScanBuildStats& s) { return fieldsRepr(s, {"points", "invalid", "projected"}); });
  py::class_<ObservationInsertStats>(m, "ObservationInsertStats", "What an insertion of observations did.")
      .def(py::init<>(), "All counts zero.")
      .def_readonly("scan", &ObservationInsertStats::scan, "The scan-building counts.")
      .def_readonly("map", &ObservationInsertStats::map, "The map-update counts.")
      .def("__repr__", [](const ObservationInsertStats& s) { return fieldsRepr(s, {"scan", "map"}); });
}

void bindNoise(py::module_& m) {
  py::class_<RangeNoiseModel> noise(m, "RangeNoiseModel", "Where the per-point range σ of the range_uncertainty model comes from.");
  py::enum_<RangeNoiseModel::Source>(noise, "Source", "The source of σ.")
      .value("std_error", RangeNoiseModel::Source::std_error, "The observation's stdError.")
      .value("depth_quadratic", RangeNoiseModel::Source::depth_quadratic, "σ(z) = a + b·z².");
  noise.def(keywordInit<RangeNoiseModel>(), "Any field as a keyword.")
      .def_readwrite("source", &RangeNoiseModel::source, "The source of σ.")
      .def_readwrite("a", &RangeNoiseModel::a, "σ(z) = a + b·z²: a (metres).")
      .def_readwrite("b", &RangeNoiseModel::b, "σ(z) = a + b·z²: b (1/metres).")
      .def("__repr__", [](const RangeNoiseModel& n) { return fieldsRepr(n, {"source", "a", "b"}); });
}

}  // namespace

void bindOptions(py::module_& m) {
  bindEnums(m);
  bindOccupancyOptions(m);
  bindMapOptions(m);
  bindStats(m);
  bindNoise(m);
}

}  // namespace rangemap::python
