#include "Arrays.h"
#include "Bindings.h"
#include "KeywordInit.h"

#include <rangemap/observation/Observation2DRangeScan.h>

#include <pybind11/stl.h>

#include <cstring>
#include <memory>

namespace rangemap::python {
namespace {

using Scan2D = Observation2DRangeScan;

template <class T>
py::array_t<T> arrayOfVector(const std::vector<T>& v) {
  auto out = newArray<T>({static_cast<py::ssize_t>(v.size())});
  if (!v.empty()) std::memcpy(out.mutable_data(), v.data(), sizeof(T) * v.size());
  return out;
}

template <class T>
std::vector<T> vectorOfArray(const py::object& value, const char* what) {
  const py::array a = asArray(value, what);
  if (a.ndim() != 1) throw py::value_error(std::string(what) + ": expected a 1-D array");
  const CArray<T> c = CArray<T>::ensure(a);
  return std::vector<T>(c.data(), c.data() + c.size());
}

/// The per-ray arrays, which must stay as long as the scan (validRange, intensity: one per ray).
void bindRays(py::class_<Scan2D, std::shared_ptr<Scan2D>>& c) {
  c.def_property(
       "scan", [](const Scan2D& s) { return arrayOfVector(s.scan); },
       [](Scan2D& s, const py::object& v) {
         s.scan = vectorOfArray<float>(v, "scan");
         s.validRange.resize(s.scan.size(), 1);
         if (s.hasIntensity()) s.intensity.resize(s.scan.size(), 0);
       },
       "Ranges (float32, metres), one per ray. Setting it resizes validRange (new rays valid) and intensity to match.")
      .def_property(
          "validRange", [](const Scan2D& s) { return arrayOfVector(s.validRange); },
          [](Scan2D& s, const py::object& v) {
            std::vector<std::uint8_t> valid = vectorOfArray<std::uint8_t>(v, "validRange");
            if (valid.size() != s.scan.size()) throw py::value_error("validRange: one value per ray of scan");
            s.validRange = std::move(valid);
          },
          "uint8 per ray: 0 = no return (the ray's range is then ignored).")
      .def_property(
          "intensity", [](const Scan2D& s) { return arrayOfVector(s.intensity); },
          [](Scan2D& s, const py::object& v) {
            std::vector<std::int32_t> values = vectorOfArray<std::int32_t>(v, "intensity");
            if (!values.empty() && values.size() != s.scan.size()) throw py::value_error("intensity: empty, or one value per ray of scan");
            s.intensity = std::move(values);
          },
          "int32 per ray (raw device values), or empty.");
}

void bindScan2D(py::module_& m) {
  py::class_<NoReturnRays>(m, "NoReturnRays",
                           "What becomes of a planar scan's rays without a return: dropped (default), or free space as MRPT's "
                           "COccupancyGridMap2D takes them (up to half the last valid range before them, never beyond max_distance).")
      .def(keywordInit<NoReturnRays>(), "Any field as a keyword; rays without a return dropped otherwise.")
      .def_readwrite("as_free_space", &NoReturnRays::as_free_space, "Rays without a return become free rays.")
      .def_readwrite("max_distance", &NoReturnRays::max_distance, "MRPT's maxDistanceInsertion (metres); ≤ 0: the scan's maxRange.")
      .def("__repr__", [](const NoReturnRays& n) { return fieldsRepr(n, {"as_free_space", "max_distance"}); });
  py::class_<Scan2D, std::shared_ptr<Scan2D>> c(
      m, "Observation2DRangeScan",
      "A planar laser scan (mrpt::obs::CObservation2DRangeScan): ranges over a fan of `aperture` radians in the sensor's "
      "XY plane, ray i at -aperture/2 + i·aperture/(N-1) when rightToLeft. Maps take it as toRangeScan3D().");
  c.def(py::init<>(), "An empty scan with MRPT's defaults (180° aperture, right to left, 80 m max range).")
      .def_readwrite("aperture", &Scan2D::aperture, "The fan's full angle (radians).")
      .def_readwrite("rightToLeft", &Scan2D::rightToLeft, "Ray order: true, the first ray to the right.")
      .def_readwrite("maxRange", &Scan2D::maxRange, "Maximum range (metres).")
      .def_readwrite("sensorPose", &Scan2D::sensorPose, "Pose of the sensor on the robot.")
      .def_readwrite("stdError", &Scan2D::stdError, "1-σ range noise (metres).")
      .def_readwrite("beamAperture", &Scan2D::beamAperture, "Angular width of one beam (radians).")
      .def_readwrite("deltaPitch", &Scan2D::deltaPitch, "Pitch change over the sweep (radians; metadata).")
      .def_readwrite("timestamp", &Scan2D::timestamp, "MRPT TTimeStamp (100-ns ticks since 1601; 0 = invalid).")
      .def_readwrite("sensorLabel", &Scan2D::sensorLabel, "The sensor's label.");
  bindRays(c);
  c.def("getScanSize", &Scan2D::getScanSize, "The number of rays.")
      .def("__len__", &Scan2D::getScanSize, "The number of rays.")
      .def("isValidRay", &Scan2D::isValidRay, py::arg("i"), "Ray i has a return: flagged valid, with a finite range > 0.")
      .def("getScanAngle", &Scan2D::getScanAngle, py::arg("i"), "Ray i's angle θ_i (radians), as MRPT's getScanAngle.")
      .def(
          "toRangeScan3D", [](const Scan2D& s, const NoReturnRays& no_return) { return std::make_shared<Observation3DRangeScan>(s.toRangeScan3D(no_return)); },
          py::arg("no_return") = NoReturnRays{},
          "The scan as an Observation3DRangeScan of sensor-frame points, one per ray (an invalid ray is the point (0,0,0), "
          "which insertion drops), with MRPT's float arithmetic; with no_return.as_free_space, free ray ends for the rays "
          "without a return. What maps insert.")
      .def("freeRayLengths", &Scan2D::freeRayLengths, py::arg("no_return"),
           "The free length each ray without a return stands for under no_return (0 for valid rays), in ray order.");
}

void bindConvertTo2DScan(py::module_& m) {
  py::class_<Points3DTo2DScanOptions>(m, "Points3DTo2DScanOptions", "Options of convertTo2DScan (MRPT's T3DPointsTo2DScanParams).")
      .def(keywordInit<Points3DTo2DScanOptions>(), "Any field as a keyword; MRPT's defaults otherwise.")
      .def_readwrite("sensorLabel", &Points3DTo2DScanOptions::sensorLabel, "The scan's label; empty: the observation's.")
      .def_readwrite("angle_sup", &Points3DTo2DScanOptions::angle_sup, "Upper half-angle of the vertical field kept (radians).")
      .def_readwrite("angle_inf", &Points3DTo2DScanOptions::angle_inf, "Lower half-angle of the vertical field kept (radians).")
      .def_readwrite("z_min", &Points3DTo2DScanOptions::z_min, "use_origin_sensor_pose: lowest robot-frame z kept.")
      .def_readwrite("z_max", &Points3DTo2DScanOptions::z_max, "use_origin_sensor_pose: highest robot-frame z kept.")
      .def_readwrite("oversampling_ratio", &Points3DTo2DScanOptions::oversampling_ratio, "Rays per image column.")
      .def_readwrite("use_origin_sensor_pose", &Points3DTo2DScanOptions::use_origin_sensor_pose,
                     "The points seen again from the robot's origin (the scan's sensor pose the identity).");
  m.def(
      "convertTo2DScan",
      [](const Observation3DRangeScan& obs, const Points3DTo2DScanOptions& options) {
        py::gil_scoped_release unlocked;
        return std::make_shared<Scan2D>(convertTo2DScan(obs, options));
      },
      py::arg("obs"), py::arg("options") = Points3DTo2DScanOptions{},
      "A virtual planar scan from a depth observation, as MRPT's CObservation3DRangeScan::convertTo2DScan (the nearest "
      "depth per column within the vertical field, or per bearing from the robot's origin).");
}

}  // namespace

void bindPlanarScans(py::module_& m) {
  bindScan2D(m);
  bindConvertTo2DScan(m);
}

}  // namespace rangemap::python
