#include "Bindings.h"

PYBIND11_MODULE(_rangemap, m) {
  using namespace rangemap::python;
  m.doc() =
      "rangemap: occupancy and point-map integration of range and depth observations (the C++ engine; "
      "import the `rangemap` package rather than this module).";
  bindErrors(m);
  bindCore(m);
  bindObservation(m);
  bindPlanarScans(m);
  bindOptions(m);
  bindInsertion(m);
  bindMaps(m);
  bindRemapping(m);
  py::module_ io = m.def_submodule("io", "File formats: map exports, rawlogs, TUM RGB-D folders, KITTI scans, trajectories.");
  bindFiles(io);
  bindReaders(io);
}
