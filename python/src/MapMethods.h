#pragma once

// The Python classes of the maps and the method groups other files add to them.

#include "GuardedMap.h"

#include <rangemap/maps/ColourOctree.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/PointCloudMap.h>
#include <rangemap/maps/VoxelMap.h>

#include <pybind11/pybind11.h>

#include <memory>

namespace rangemap::python {

template <class Map>
using MapClass = py::class_<GuardedMap<Map>, std::shared_ptr<GuardedMap<Map>>>;

/// occupancyAt, stateAt, castRay(s), occupied cells in a box (QueryBindings.cpp).
void addQueries(MapClass<VoxelMap>& c);
void addQueries(MapClass<OccupancyOctree>& c);
void addQueries(MapClass<ColourOctree>& c);

/// insertPointCloud, insertObservation, insertObservations (InsertBindings.cpp).
void addInsertion(MapClass<VoxelMap>& c);
void addInsertion(MapClass<OccupancyOctree>& c);
void addInsertion(MapClass<ColourOctree>& c);
void addInsertion(MapClass<PointCloudMap>& c);

}  // namespace rangemap::python
