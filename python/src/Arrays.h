#pragma once

// NumPy ↔ C++ conversions shared by the bindings. Inputs are read in place when their layout
// allows (C-contiguous, the expected dtype); results are returned as new NumPy arrays filled
// from C++, never element by element from Python.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <rangemap/core/RGB8.h>

#include <Eigen/Core>

#include <cstring>
#include <optional>

#include <cstdint>
#include <string>
#include <vector>

namespace rangemap::python {

namespace py = pybind11;

template <class T>
using CArray = py::array_t<T, py::array::c_style | py::array::forcecast>;

/// The row count of an N×3 array (a single 3-vector counts as N = 1). Throws ValueError naming
/// `what` for any other shape.
std::size_t rowsOfPoints(const py::array& a, const char* what);

/// Whether `a` is one 3-vector (shape (3,)) rather than an N×3 array.
inline bool isSinglePoint(const py::array& a) { return a.ndim() == 1; }

/// A new C-ordered array of this shape, to be filled from C++.
template <class T>
py::array_t<T> newArray(std::vector<py::ssize_t> shape) {
  return py::array_t<T>(std::move(shape));
}

/// `a` itself, once checked to be N×3 (or one 3-vector).
inline const CArray<double>& pointsAsDouble(const CArray<double>& a, const char* what) {
  rowsOfPoints(a, what);
  return a;
}

/// A NumPy array of any array-like (a list of lists, say); TypeError naming `what` otherwise.
py::array asArray(const py::object& o, const char* what);

/// N×3 uint8 colours (R, G, B) checked to have `rows` rows.
CArray<std::uint8_t> coloursOf(const py::array& a, std::size_t rows, const char* what);

/// An N×3 array of the vectors (float32 or float64, as T).
template <class T, class Vector>
py::array_t<T> arrayOfVectors(const std::vector<Vector>& v) {
  auto out = newArray<T>({static_cast<py::ssize_t>(v.size()), 3});
  auto w = out.template mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (int k = 0; k < 3; ++k) w(static_cast<py::ssize_t>(i), k) = static_cast<T>(v[i][k]);
  }
  return out;
}

/// Colours as an N×3 uint8 array (R, G, B).
inline py::array_t<std::uint8_t> arrayOfColours(const std::vector<RGB8>& colours) {
  auto out = newArray<std::uint8_t>({static_cast<py::ssize_t>(colours.size()), 3});
  std::memcpy(out.mutable_data(), colours.data(), 3 * colours.size());
  return out;
}

/// A colour as an (r, g, b) tuple, or None.
inline py::object colourTuple(const std::optional<RGB8>& c) {
  return c ? py::object(py::make_tuple(c->r, c->g, c->b)) : py::object(py::none());
}

}  // namespace rangemap::python
