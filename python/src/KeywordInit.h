#pragma once

#include <pybind11/pybind11.h>

#include <string>

namespace rangemap::python {

namespace py = pybind11;

/// A constructor taking any of the struct's fields as keywords (OccupancyOptions(resolution=0.05)),
/// the C++ defaults for the others; an unknown keyword is a TypeError naming it.
template <class T>
auto keywordInit() {
  return py::init([](const py::kwargs& fields) {
    py::object value = py::cast(T{});
    for (const auto& [key, v] : fields) {
      const std::string name = py::cast<std::string>(key);
      if (name.starts_with("_") || !py::hasattr(value, name.c_str())) {
        throw py::type_error(std::string(py::str(value.get_type().attr("__name__"))) + ": no field named '" + name + "'");
      }
      value.attr(name.c_str()) = v;
    }
    return value.cast<T>();
  });
}

/// "Name(field=value, ...)" of the listed fields, for __repr__.
template <class T>
std::string fieldsRepr(const T& t, std::initializer_list<const char*> fields) {
  py::object value = py::cast(t);
  std::string out = std::string(py::str(value.get_type().attr("__name__"))) + "(";
  bool first = true;
  for (const char* f : fields) {
    out += (first ? "" : ", ") + std::string(f) + "=" + std::string(py::repr(value.attr(f)));
    first = false;
  }
  return out + ")";
}

}  // namespace rangemap::python
