#include "Arrays.h"

namespace rangemap::python {

std::size_t rowsOfPoints(const py::array& a, const char* what) {
  if (a.ndim() == 1 && a.shape(0) == 3) return 1;
  if (a.ndim() == 2 && a.shape(1) == 3) return static_cast<std::size_t>(a.shape(0));
  std::string shape = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
  throw py::value_error(std::string(what) + ": expected an N×3 array (or one 3-vector), got shape " + shape + ")");
}

py::array asArray(const py::object& o, const char* what) {
  py::array a = py::array::ensure(o);
  if (!a) {
    PyErr_Clear();
    throw py::type_error(std::string(what) + ": expected an array");
  }
  return a;
}

CArray<std::uint8_t> coloursOf(const py::array& a, std::size_t rows, const char* what) {
  if (a.ndim() != 2 || a.shape(1) != 3 || static_cast<std::size_t>(a.shape(0)) != rows) {
    throw py::value_error(std::string(what) + ": expected " + std::to_string(rows) + "×3 uint8 colours (R, G, B)");
  }
  return CArray<std::uint8_t>::ensure(a);
}

}  // namespace rangemap::python
