#include "Arrays.h"
#include "Bindings.h"

#include <rangemap/observation/Observation3DRangeScan.h>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <opencv2/core.hpp>

#include <cstring>
#include <memory>

namespace rangemap::python {
namespace {

using Obs = Observation3DRangeScan;

py::array_t<float> arrayOfRangeImage(const RangeImage& image) {
  auto out = newArray<float>({image.rows(), image.cols()});
  std::memcpy(out.mutable_data(), image.data(), sizeof(float) * static_cast<std::size_t>(image.size()));
  return out;
}

/// A float image in metres, or an integer one in `units` metres per count (as a depth PNG holds
/// it), as a RangeImage; each count becomes float(count)·units, as the TUM reader computes it.
RangeImage rangeImageOf(const py::array& a, float units) {
  if (a.ndim() != 2) throw py::value_error("range image: expected a 2-D array (rows × columns)");
  RangeImage image(a.shape(0), a.shape(1));
  const char kind = a.dtype().kind();
  if (kind == 'u' || kind == 'i') {
    const CArray<double> counts = CArray<double>::ensure(a);
    for (Eigen::Index i = 0; i < image.size(); ++i) image.data()[i] = static_cast<float>(counts.data()[i]) * units;
  } else {
    const CArray<float> metres = CArray<float>::ensure(a);
    std::memcpy(image.data(), metres.data(), sizeof(float) * static_cast<std::size_t>(image.size()));
  }
  return image;
}

cv::Mat matOfArray(const py::array& a, const char* what) {
  const int channels = a.ndim() == 2 ? 1 : a.ndim() == 3 ? static_cast<int>(a.shape(2)) : 0;
  const bool u8 = py::isinstance<py::array_t<std::uint8_t>>(a), u16 = py::isinstance<py::array_t<std::uint16_t>>(a);
  if (channels == 0 || (!u8 && !u16) || (u16 && channels != 1) || (channels != 1 && channels != 3 && channels != 4)) {
    throw py::value_error(std::string(what) + ": expected uint8 H×W, H×W×3 (BGR) or H×W×4 (BGRA), or uint16 H×W");
  }
  const int type = u16 ? CV_16UC1 : CV_MAKETYPE(CV_8U, channels);
  const py::array c = u16 ? py::array(CArray<std::uint16_t>::ensure(a)) : py::array(CArray<std::uint8_t>::ensure(a));
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), type, const_cast<void*>(c.data())).clone();
}

py::object arrayOfMat(const cv::Mat& m) {
  if (m.empty()) return py::none();
  std::vector<py::ssize_t> shape{m.rows, m.cols};
  if (m.channels() > 1) shape.push_back(m.channels());
  const cv::Mat dense = m.isContinuous() ? m : m.clone();
  if (m.depth() == CV_16U) {
    auto out = newArray<std::uint16_t>(shape);
    std::memcpy(out.mutable_data(), dense.data, dense.total() * dense.elemSize());
    return out;
  }
  auto out = newArray<std::uint8_t>(shape);
  std::memcpy(out.mutable_data(), dense.data, dense.total() * dense.elemSize());
  return out;
}

py::array_t<float> points3DOf(const Obs& o) {
  o.load();
  auto out = newArray<float>({static_cast<py::ssize_t>(o.points3D_x.size()), 3});
  auto w = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < o.points3D_x.size(); ++i) {
    w(py::ssize_t(i), 0) = o.points3D_x[i], w(py::ssize_t(i), 1) = o.points3D_y[i], w(py::ssize_t(i), 2) = o.points3D_z[i];
  }
  return out;
}

void setPoints3D(Obs& o, const py::object& value) {
  const py::array a = asArray(value, "points3D");
  const std::size_t n = rowsOfPoints(a, "points3D");
  const CArray<float> p = CArray<float>::ensure(a);
  o.resizePoints3DVectors(n);
  for (std::size_t i = 0; i < n; ++i) {
    o.points3D_x[i] = p.data()[3 * i], o.points3D_y[i] = p.data()[3 * i + 1], o.points3D_z[i] = p.data()[3 * i + 2];
  }
  std::fill(o.points3D_idxs_x.begin(), o.points3D_idxs_x.end(), 0);
  std::fill(o.points3D_idxs_y.begin(), o.points3D_idxs_y.end(), 0);
  o.points3D_rgb.clear();
  o.points3D_intensity.clear();
  o.hasPoints3D = true;
}

py::array_t<std::uint8_t> coloursOfPoints(const Obs& o) { return arrayOfColours(o.points3D_rgb); }

void setColoursOfPoints(Obs& o, const py::object& a) {
  const CArray<std::uint8_t> c = coloursOf(asArray(a, "points3D_rgb"), o.points3D_x.size(), "points3D_rgb");
  o.points3D_rgb.resize(o.points3D_x.size());
  std::memcpy(o.points3D_rgb.data(), c.data(), 3 * o.points3D_rgb.size());
}

void bindImages(py::class_<Obs, std::shared_ptr<Obs>>& c) {
  c.def_readwrite("hasRangeImage", &Obs::hasRangeImage, "True when rangeImage holds data.")
      .def_property(
          "rangeImage", [](const Obs& o) { return (o.load(), arrayOfRangeImage(o.rangeImage)); },
          [](Obs& o, const py::object& a) {
            o.rangeImage = rangeImageOf(asArray(a, "rangeImage"), o.rangeUnits);
            o.hasRangeImage = true;
          },
          "The range image (float32 rows × columns, metres; a copy). Assigning an integer array scales it by rangeUnits.")
      .def_readwrite("range_is_depth", &Obs::range_is_depth,
                     "True: values are depths along +X (Kinect-like); False: Euclidean ranges (time-of-flight).")
      .def_readwrite("rangeUnits", &Obs::rangeUnits, "Metres per unit of integer range images (files, integer arrays).")
      .def_property(
          "rangeImageOtherLayers",
          [](const Obs& o) {
            py::dict d;
            for (const auto& [name, image] : o.rangeImageOtherLayers) d[py::str(name)] = arrayOfRangeImage(image);
            return d;
          },
          [](Obs& o, const py::dict& d) {
            o.rangeImageOtherLayers.clear();
            for (const auto& [name, image] : d) o.rangeImageOtherLayers[py::cast<std::string>(name)] = rangeImageOf(asArray(py::reinterpret_borrow<py::object>(image), "rangeImageOtherLayers"), o.rangeUnits);
          },
          "Further range layers of the same size by name (copies), e.g. a LiDAR's LAST return.")
      .def_readwrite("hasIntensityImage", &Obs::hasIntensityImage, "True when intensityImage holds data.")
      .def_property(
          "intensityImage", [](const Obs& o) { return (o.load(), arrayOfMat(o.intensityImage)); },
          [](Obs& o, const py::object& a) {
            o.intensityImage = matOfArray(asArray(a, "intensityImage"), "intensityImage");
            o.hasIntensityImage = true;
          },
          "The intensity image (a copy): uint8 H×W grey, H×W×3 in OpenCV's BGR order, H×W×4 BGRA, or uint16 H×W.")
      .def_readwrite("hasConfidenceImage", &Obs::hasConfidenceImage, "True when confidenceImage holds data.")
      .def_property(
          "confidenceImage", [](const Obs& o) { return (o.load(), arrayOfMat(o.confidenceImage)); },
          [](Obs& o, const py::object& a) {
            o.confidenceImage = matOfArray(asArray(a, "confidenceImage"), "confidenceImage");
            o.hasConfidenceImage = true;
          },
          "The confidence image (uint8 H×W, 255 = highest; a copy).");
}

void bindPoints(py::class_<Obs, std::shared_ptr<Obs>>& c) {
  c.def_readwrite("hasPoints3D", &Obs::hasPoints3D, "True when the observation holds 3D points.")
      .def_property("points3D", &points3DOf, &setPoints3D,
                    "The 3D points in the sensor frame (float32 N×3, metres; a copy). Assigning replaces them.")
      .def_property_readonly(
          "points3D_idxs",
          [](const Obs& o) {
            auto out = newArray<std::uint16_t>({static_cast<py::ssize_t>(o.points3D_idxs_x.size()), 2});
            auto w = out.mutable_unchecked<2>();
            for (std::size_t i = 0; i < o.points3D_idxs_x.size(); ++i) w(py::ssize_t(i), 0) = o.points3D_idxs_x[i], w(py::ssize_t(i), 1) = o.points3D_idxs_y[i];
            return out;
          },
          "Pixel (column, row) of each point (uint16 N×2).")
      .def_property("points3D_rgb", &coloursOfPoints, &setColoursOfPoints, "Colour per point (uint8 N×3, R G B), or empty.")
      .def_property(
          "points3D_intensity",
          [](const Obs& o) { return py::array_t<float>(static_cast<py::ssize_t>(o.points3D_intensity.size()), o.points3D_intensity.data()); },
          [](Obs& o, const CArray<float>& a) { o.points3D_intensity.assign(a.data(), a.data() + a.size()); },
          "Intensity per point (float32 N), e.g. LiDAR reflectance, or empty.")
      .def_property(
          "freeRayEnds", [](const Obs& o) { return arrayOfVectors<float>(o.freeRayEnds); },
          [](Obs& o, const py::object& value) {
            const py::array a = asArray(value, "freeRayEnds");
            const std::size_t n = rowsOfPoints(a, "freeRayEnds");
            const CArray<float> p = CArray<float>::ensure(a);
            o.freeRayEnds.resize(n);
            for (std::size_t i = 0; i < n; ++i) o.freeRayEnds[i] = Eigen::Vector3f(p.data()[3 * i], p.data()[3 * i + 1], p.data()[3 * i + 2]);
          },
          "Sensor-frame ends of rays that saw no return but cross free space (float32 N×3): maps clear up to each, mark "
          "nothing occupied (rangemap's own; toRangeScan3D with NoReturnRays fills them).");
}

void bindCalibration(py::class_<Obs, std::shared_ptr<Obs>>& c) {
  c.def_readwrite("cameraParams", &Obs::cameraParams, "Intrinsics of the depth camera.")
      .def_readwrite("cameraParamsIntensity", &Obs::cameraParamsIntensity, "Intrinsics of the intensity camera.")
      .def_readwrite("relativePoseIntensityWRTDepth", &Obs::relativePoseIntensityWRTDepth,
                     "Pose of the intensity camera's optical frame in the depth sensor frame.")
      .def_readwrite("sensorPose", &Obs::sensorPose, "Pose of the observation (sensor) frame on the robot.")
      .def_readwrite("maxRange", &Obs::maxRange, "Maximum range of the device (metres; metadata).")
      .def_readwrite("stdError", &Obs::stdError, "1-σ range noise (metres), for the range_uncertainty sensor model.")
      .def_readwrite("timestamp", &Obs::timestamp, "MRPT TTimeStamp (100-ns ticks since 1601; 0 = invalid).")
      .def_readwrite("sensorLabel", &Obs::sensorLabel, "The sensor's label.")
      .def("doDepthAndIntensityCamerasCoincide", &Obs::doDepthAndIntensityCamerasCoincide,
           "True when relativePoseIntensityWRTDepth is the pure optical rotation.")
      .def_static(
          "recoverCameraCalibrationParameters",
          [](const Obs& obs, double camera_offset) {
            TCamera cam;
            const double error = Obs::recoverCameraCalibrationParameters(obs, cam, camera_offset);
            return py::make_tuple(cam, error);
          },
          py::arg("obs"), py::arg("camera_offset") = 0.01,
          "Recovers the depth camera's intrinsics from a range image and its cloud: (camera, mean reprojection error in pixels).");
}

void bindProjection(py::class_<Obs, std::shared_ptr<Obs>>& c) {
  c.def(
       "project3DPointsFromDepthImage",
       [](Obs& o, bool use_lut, bool compute_colour, bool only_points_with_colour) {
         py::gil_scoped_release unlocked;
         o.project3DPointsFromDepthImage(ProjectionOptions{use_lut, compute_colour, only_points_with_colour});
       },
       py::arg("use_lut") = true, py::arg("compute_colour") = false, py::arg("only_points_with_colour") = false,
       "Computes points3D from rangeImage and cameraParams (row-major pixel order; pixels ≤ 0, NaN or inf skipped).")
      .def("computePointColours", &Obs::computePointColours, py::arg("only_points_with_colour") = false,
           "Colours for the current points from the intensity image.")
      .def(
          "getZoneAsObs",
          [](const Obs& o, unsigned r1, unsigned r2, unsigned c1, unsigned c2) {
            auto zone = std::make_shared<Obs>();
            o.getZoneAsObs(*zone, r1, r2, c1, c2);
            return zone;
          },
          py::arg("r1"), py::arg("r2"), py::arg("c1"), py::arg("c2"),
          "Rows [r1, r2) × columns [c1, c2) as a new observation (images, points and intrinsics cropped).")
      .def("load", &Obs::load, "Reads externally stored fields into memory (FileError naming the file).")
      .def("unload", &Obs::unload, "Frees externally stored fields (load() brings them back).")
      .def("clone", [](const Obs& o) { return std::shared_ptr<Obs>(o.clone()); }, "A deep copy.")
      .def("points3D_isExternallyStored", &Obs::points3D_isExternallyStored, "Points live in an external file.")
      .def("rangeImage_isExternallyStored", &Obs::rangeImage_isExternallyStored, "The range image lives in an external file.")
      .def("setExternalStorageBaseDir", &Obs::setExternalStorageBaseDir, py::arg("dir"),
           "The folder relative external file names are resolved against.");
}

/// The keyword constructor: every argument optional, the observation's defaults otherwise.
std::shared_ptr<Obs> makeObservation(const py::object& range_image, const py::object& camera, const py::object& intensity,
                                     const py::object& points, const py::object& sensor_pose, bool range_is_depth,
                                     float range_units) {
  auto o = std::make_shared<Obs>();
  o->rangeUnits = range_units;
  o->range_is_depth = range_is_depth;
  if (!camera.is_none()) o->cameraParams = o->cameraParamsIntensity = camera.cast<TCamera>();
  if (!sensor_pose.is_none()) o->sensorPose = sensor_pose.cast<Pose3D>();
  if (!range_image.is_none()) {
    o->rangeImage = rangeImageOf(asArray(range_image, "rangeImage"), range_units);
    o->hasRangeImage = true;
    if (!camera.is_none()) o->cameraParams.ncols = std::uint32_t(o->rangeImage.cols()), o->cameraParams.nrows = std::uint32_t(o->rangeImage.rows());
  }
  if (!intensity.is_none()) {
    o->intensityImage = matOfArray(asArray(intensity, "intensityImage"), "intensityImage");
    o->hasIntensityImage = true;
  }
  if (!points.is_none()) setPoints3D(*o, points);
  return o;
}

}  // namespace

void bindObservation(py::module_& m) {
  py::class_<Obs, std::shared_ptr<Obs>> c(m, "Observation3DRangeScan",
                                          "A 3D range-image observation (MRPT's CObservation3DRangeScan): range, intensity and "
                                          "confidence images, 3D points in the sensor frame (+X forward), cameras and poses.");
  c.def(py::init(&makeObservation), py::arg("rangeImage") = py::none(), py::arg("cameraParams") = py::none(),
        py::arg("intensityImage") = py::none(), py::arg("points3D") = py::none(), py::arg("sensorPose") = py::none(),
        py::arg("range_is_depth") = true, py::arg("rangeUnits") = 0.001f,
        "An observation from NumPy arrays: a range image (float metres, or integer counts of rangeUnits metres), the "
        "depth camera (also used for the intensity camera), an intensity image (BGR), sensor-frame points (N×3).");
  bindImages(c);
  bindPoints(c);
  bindCalibration(c);
  bindProjection(c);
}

}  // namespace rangemap::python
