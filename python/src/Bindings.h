#pragma once

// The pieces of the rangemap._rangemap module, one per area of the library; Module.cpp calls
// them in dependency order (a type is registered before a signature names it).

#include <pybind11/pybind11.h>

namespace rangemap::python {

namespace py = pybind11;

void bindErrors(py::module_& m);
void bindCore(py::module_& m);
void bindObservation(py::module_& m);
void bindPlanarScans(py::module_& m);
void bindOptions(py::module_& m);
void bindMaps(py::module_& m);
void bindInsertion(py::module_& m);
void bindRemapping(py::module_& m);
void bindFiles(py::module_& io);
void bindReaders(py::module_& io);
void bindMapSets(py::module_& io);

}  // namespace rangemap::python
