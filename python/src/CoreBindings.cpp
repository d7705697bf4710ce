#include "Arrays.h"
#include "Bindings.h"

#include <rangemap/core/KernelLevel.h>
#include <rangemap/core/Pose3D.h>
#include <rangemap/core/TCamera.h>
#include <rangemap/core/Timestamp.h>
#include <rangemap/files/FileError.h>

#include <pybind11/eigen.h>
#include <pybind11/operators.h>
#include <pybind11/stl.h>

#include <cstdio>

namespace rangemap::python {
namespace {

/// p ↦ R·p + t (or its inverse) for one 3-vector or every row of an N×3 array.
py::array transformPoints(const Pose3D& pose, const CArray<double>& points, bool inverse) {
  const CArray<double>& in = pointsAsDouble(points, inverse ? "inverseComposePoint" : "composePoint");
  const std::size_t n = rowsOfPoints(in, "points");
  auto out = newArray<double>(isSinglePoint(in) ? std::vector<py::ssize_t>{3} : std::vector<py::ssize_t>{py::ssize_t(n), 3});
  const double* src = in.data();
  double* dst = out.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p(src[3 * i], src[3 * i + 1], src[3 * i + 2]);
    Eigen::Map<Eigen::Vector3d>(dst + 3 * i) = inverse ? pose.inverseComposePoint(p) : pose.composePoint(p);
  }
  return out;
}

Pose3D poseFromMatrix(const Eigen::Matrix4d& T) {
  if (!T.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-12)) {
    throw py::value_error("Pose3D: the last row of a 4×4 pose matrix must be [0, 0, 0, 1]");
  }
  return Pose3D(Eigen::Vector3d(T.block<3, 1>(0, 3)), Eigen::Matrix3d(T.block<3, 3>(0, 0)));
}

std::string poseRepr(const Pose3D& p) {
  char text[200];
  std::snprintf(text, sizeof text, "Pose3D(x=%.6g, y=%.6g, z=%.6g, yaw=%.6g, pitch=%.6g, roll=%.6g)", p.x(), p.y(), p.z(), p.yaw(),
                p.pitch(), p.roll());
  return text;
}

void bindPoseConstructors(py::class_<Pose3D>& c) {
  c.def(py::init<>(), "The identity pose.")
      .def(py::init<double, double, double, double, double, double>(), py::arg("x"), py::arg("y"), py::arg("z"),
           py::arg("yaw") = 0.0, py::arg("pitch") = 0.0, py::arg("roll") = 0.0,
           "From a translation (metres) and yaw, pitch, roll (radians), MRPT's order: R = Rz(yaw)·Ry(pitch)·Rx(roll).")
      .def(py::init(&poseFromMatrix), py::arg("matrix"),
           "From a 4×4 homogeneous matrix [R t; 0 0 0 1]; ValueError unless R is a rotation within 1e-6.")
      .def_static("FromQuaternion", py::overload_cast<double, double, double, double, double, double, double>(&Pose3D::FromQuaternion),
                  py::arg("x"), py::arg("y"), py::arg("z"), py::arg("qw"), py::arg("qx"), py::arg("qy"), py::arg("qz"),
                  "From a translation and a quaternion (qw, qx, qy, qz), normalised; ValueError for a zero or non-finite one.")
      .def_static("FromDegrees", &Pose3D::FromDegrees, py::arg("x"), py::arg("y"), py::arg("z"), py::arg("yaw_deg"),
                  py::arg("pitch_deg"), py::arg("roll_deg"), "From a translation and yaw, pitch, roll in degrees.");
}

void bindPoseAccessors(py::class_<Pose3D>& c) {
  c.def_property_readonly("x", &Pose3D::x, "Translation x (metres).")
      .def_property_readonly("y", &Pose3D::y, "Translation y (metres).")
      .def_property_readonly("z", &Pose3D::z, "Translation z (metres).")
      .def_property_readonly("yaw", &Pose3D::yaw, "Rotation about Z (radians), recovered as MRPT does.")
      .def_property_readonly("pitch", &Pose3D::pitch, "Rotation about Y (radians), in [−π/2, π/2].")
      .def_property_readonly("roll", &Pose3D::roll, "Rotation about X (radians); 0 at gimbal lock.")
      .def("translation", &Pose3D::translation, "The translation as a 3-vector.")
      .def("rotation", &Pose3D::rotation, "The 3×3 rotation matrix.")
      .def(
          "quaternion",
          [](const Pose3D& p) {
            const Eigen::Quaterniond q = p.quaternion();
            return py::make_tuple(q.w(), q.x(), q.y(), q.z());
          },
          "The rotation as a unit quaternion (qw, qx, qy, qz).")
      .def(
          "asIsometry", [](const Pose3D& p) { return Eigen::Matrix4d(p.asIsometry().matrix()); },
          "The 4×4 homogeneous matrix [R t; 0 0 0 1].")
      .def("__repr__", &poseRepr);
}

void bindPoseAlgebra(py::class_<Pose3D>& c) {
  c.def("compose", &Pose3D::compose, py::arg("other"), "this ⊕ other: (t + R·t_other, R·R_other).")
      .def("inverse", &Pose3D::inverse, "The inverse pose (Rᵀ, −Rᵀt).")
      .def("inverseCompose", &Pose3D::inverseCompose, py::arg("reference"),
           "reference⁻¹ ⊕ this: this pose seen from the frame of `reference`.")
      .def("__add__", &Pose3D::compose, py::arg("other"), "this ⊕ other.")
      .def("__sub__", &Pose3D::inverseCompose, py::arg("reference"), "this ⊖ reference = reference⁻¹ ⊕ this.")
      .def(
          "composePoint", [](const Pose3D& p, const CArray<double>& points) { return transformPoints(p, points, false); }, py::arg("points"),
          "R·p + t for one 3-vector or each row of an N×3 array (local frame → parent frame).")
      .def(
          "inverseComposePoint", [](const Pose3D& p, const CArray<double>& points) { return transformPoints(p, points, true); },
          py::arg("points"), "Rᵀ(p − t) for one 3-vector or each row of an N×3 array (parent frame → local frame).")
      .def("isApprox", &Pose3D::isApprox, py::arg("other"), py::arg("eps"),
           "True when translations and every rotation entry differ by at most eps.")
      .def("isIdentity", &Pose3D::isIdentity, "The exact identity test.");
}

void bindCamera(py::module_& m) {
  py::enum_<DistortionModel>(m, "DistortionModel", "Lens distortion models, with MRPT 2.4+'s numbering.")
      .value("none", DistortionModel::none)
      .value("plumb_bob", DistortionModel::plumb_bob)
      .value("kannala_brandt", DistortionModel::kannala_brandt);
  py::class_<TCamera>(m, "TCamera",
                      "Pinhole intrinsics and lens distortion (mrpt::img::TCamera). Pixel (c, r) = column, row; "
                      "dist = k1, k2, p1, p2, k3, k4, k5, k6.")
      .def(py::init<>(), "MRPT's defaults: 640×480 with all-zero intrinsics (not set).")
      .def(py::init([](std::uint32_t ncols, std::uint32_t nrows, double fx, double fy, double cx, double cy) {
             TCamera c;
             c.ncols = ncols, c.nrows = nrows, c.fx = fx, c.fy = fy, c.cx = cx, c.cy = cy;
             return c;
           }),
           py::arg("ncols"), py::arg("nrows"), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"),
           "An undistorted pinhole camera of this size and intrinsics (pixels).")
      .def_readwrite("ncols", &TCamera::ncols, "Image width (pixels).")
      .def_readwrite("nrows", &TCamera::nrows, "Image height (pixels).")
      .def_readwrite("fx", &TCamera::fx, "Focal length along columns (pixels).")
      .def_readwrite("fy", &TCamera::fy, "Focal length along rows (pixels).")
      .def_readwrite("cx", &TCamera::cx, "Principal point column (pixels).")
      .def_readwrite("cy", &TCamera::cy, "Principal point row (pixels).")
      .def_readwrite("dist", &TCamera::dist, "Distortion coefficients k1, k2, p1, p2, k3, k4, k5, k6.")
      .def_readwrite("distortion", &TCamera::distortion, "The distortion model.")
      .def_readwrite("focalLengthMeters", &TCamera::focalLengthMeters, "Informational focal length (metres).")
      .def_readwrite("cameraName", &TCamera::cameraName, "The camera's name.")
      .def("isValid", &TCamera::isValid, "fx, fy non-zero and every parameter finite.")
      .def("hasDistortion", &TCamera::hasDistortion, "The model is plumb_bob with some non-zero coefficient.")
      .def("intrinsicMatrix", &TCamera::intrinsicMatrix, "K = [fx 0 cx; 0 fy cy; 0 0 1].")
      .def("setIntrinsicMatrix", &TCamera::setIntrinsicMatrix, py::arg("K"), "Sets fx, fy, cx, cy from K.")
      .def(py::self == py::self)  // NOLINT(misc-redundant-expression)
      .def("__repr__", [](const TCamera& c) {
        return "TCamera(" + std::to_string(c.ncols) + "×" + std::to_string(c.nrows) + ", fx=" + std::to_string(c.fx) +
               ", fy=" + std::to_string(c.fy) + ", cx=" + std::to_string(c.cx) + ", cy=" + std::to_string(c.cy) + ")";
      });
}

void bindKernelsAndTime(py::module_& m) {
  py::enum_<KernelLevel>(m, "KernelLevel", "The vector instruction set the kernels use.")
      .value("scalar", KernelLevel::scalar)
      .value("avx2", KernelLevel::avx2)
      .value("avx512", KernelLevel::avx512);
  m.def("kernelLevel", &kernelLevel, "The kernel level in use (detected once, or forced).");
  m.def("forceKernelLevel", &forceKernelLevel, py::arg("level"),
        "Forces a kernel level (None: back to detection), e.g. to compare with the scalar kernels.");
  m.def("timestampFromUnixSeconds", &timestampFromUnixSeconds, py::arg("unix_seconds"),
        "Unix seconds → MRPT TTimeStamp (100-ns ticks since 1601).");
  m.def("timestampToUnixSeconds", &timestampToUnixSeconds, py::arg("t"), "MRPT TTimeStamp → Unix seconds.");
}

}  // namespace

void bindErrors(py::module_& m) {
  static py::exception<FileError> file_error(m, "FileError", PyExc_OSError);
  file_error.doc() = "A file could not be read or written; the message names the file and the byte offset or line.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const FileError& e) {
      py::object err = py::handle(file_error.ptr())(e.what());
      err.attr("path") = e.path();
      err.attr("offset") = e.offset() ? py::cast(*e.offset()) : py::none();
      err.attr("line") = e.line() ? py::cast(*e.line()) : py::none();
      PyErr_SetObject(file_error.ptr(), err.ptr());
    }
  });
}

void bindCore(py::module_& m) {
  py::class_<Pose3D> pose(m, "Pose3D",
                          "A rigid 6D pose in double precision with MRPT's CPose3D conventions (yaw, pitch, roll; "
                          "A ⊕ B = A + B; A ⊖ B = A − B). Maps local points to its parent frame.");
  bindPoseConstructors(pose);
  bindPoseAccessors(pose);
  bindPoseAlgebra(pose);
  m.def("opticalFrameInSensorFrame", &opticalFrameInSensorFrame,
        "The rotation from a sensor frame (+X forward) to a camera optical frame (z forward): yaw −90°, roll −90°.");
  bindCamera(m);
  bindKernelsAndTime(m);
}

}  // namespace rangemap::python
