# MRPT 2.5.8 itself as the reference for the rawlogs rangemap reads and writes (as OctoMap and PCL
# are elsewhere): linked by these tests only, never by the libraries. scripts/install-deps.sh
# installs it; a machine without it builds the rest and says so.
find_package(mrpt-obs QUIET)
find_package(mrpt-maps QUIET)
if(NOT mrpt-obs_FOUND OR NOT mrpt-maps_FOUND)
  message(WARNING "MRPT (libmrpt-obs-dev, libmrpt-maps-dev) not found: the MRPT interop tests are not built")
  return()
endif()
rangemap_add_test(test_mrpt_interop
  SOURCES test_mrpt_rawlogs.cpp test_mrpt_planar.cpp test_mrpt_projection.cpp
  LIBS rangemap::observation_io mrpt::obs mrpt::maps)

if(RANGEMAP_BUILD_APPS)
  rangemap_add_test(test_mrpt_map_build
    SOURCES test_mrpt_map_build.cpp
    LIBS mrpt::obs mrpt::maps rangemap::maps rangemap::observation_io rangemap::pcl_io)
  target_include_directories(test_mrpt_map_build PRIVATE ${PROJECT_SOURCE_DIR}/tests/apps)
  target_compile_definitions(test_mrpt_map_build PRIVATE MAP_BUILD="$<TARGET_FILE:map-build>")
  add_dependencies(test_mrpt_map_build map-build)
endif()
