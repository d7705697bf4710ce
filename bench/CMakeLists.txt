find_package(benchmark REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)

function(rangemap_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  # The fixtures (tests/support) give the benchmarks the inputs the tests check.
  target_link_libraries(${name} PRIVATE benchmark::benchmark rangemap_fixtures ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  rangemap_set_warnings(${name})
endfunction()

rangemap_add_bench(bench_projection
  SOURCES bench_projection.cpp
  LIBS rangemap::maps rangemap::observation opencv_imgcodecs)

rangemap_add_bench(bench_octree
  SOURCES bench_octree.cpp
  LIBS rangemap::maps rangemap::observation opencv_imgcodecs)

# Saving and loading a voxel map: .vdb beside .bt.
rangemap_add_bench(bench_map_files
  SOURCES bench_map_files.cpp
  LIBS rangemap::maps_io opencv_imgcodecs)

# Exact re-mapping after a loop closure beside a rebuild (the shared TUM frames).
rangemap_add_bench(bench_remap
  SOURCES bench_remap.cpp
  LIBS rangemap::integration rangemap::observation_io)

# Maps queried while they grow (LiveMap), alone and with query threads.
rangemap_add_bench(bench_live_map
  SOURCES bench_live_map.cpp
  LIBS rangemap::integration opencv_imgcodecs)

# pcl::VoxelGrid is only the baseline of a benchmark: its library is found here, not for the project.
find_library(RANGEMAP_BENCH_PCL_FILTERS pcl_filters)
if(RANGEMAP_BENCH_PCL_FILTERS)
  rangemap_add_bench(bench_voxel_map
    SOURCES bench_voxel_map.cpp
    LIBS rangemap::maps rangemap::observation rangemap::pcl_io ${RANGEMAP_BENCH_PCL_FILTERS} opencv_imgcodecs)
endif()

# map-build end to end: needs the app, and the shared TUM frames at run time. Its peak memory
# comes from peak-rss, a small program that spawns it (see QuietProcess.h).
if(TARGET map-build)
  add_executable(peak-rss probes/peak_rss.cpp)
  rangemap_set_warnings(peak-rss)
  rangemap_add_bench(bench_map_build
    SOURCES bench_map_build.cpp
    LIBS rangemap::observation_io rangemap::octomap opencv_imgcodecs)
  target_compile_definitions(bench_map_build PRIVATE MAP_BUILD="$<TARGET_FILE:map-build>" PEAK_RSS="$<TARGET_FILE:peak-rss>")
  add_dependencies(bench_map_build map-build peak-rss)

  # Tiled map-build on a synthetic city (synth-city writes it when the benchmark starts).
  find_package(nlohmann_json REQUIRED)
  rangemap_add_bench(bench_tiled_build
    SOURCES bench_tiled_build.cpp
    LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(bench_tiled_build PRIVATE MAP_BUILD="$<TARGET_FILE:map-build>" SYNTH_CITY="$<TARGET_FILE:synth-city>"
                             PEAK_RSS="$<TARGET_FILE:peak-rss>")
  add_dependencies(bench_tiled_build map-build synth-city peak-rss)
endif()

# A benchmark beside two probes: small programs, one linking the baseline's library and one
# rangemap's, that the benchmark runs as fresh processes so that start-up (loading the shared
# libraries each pulls in) is counted. The benchmark finds them through <MACRO>_BASELINE and
# <MACRO>_RANGEMAP.
function(rangemap_add_probed_bench name)
  cmake_parse_arguments(ARG "" "MACRO;BASELINE_SOURCE;BASELINE_LIB;RANGEMAP_SOURCE;RANGEMAP_LIB" "LIBS" ${ARGN})
  string(REPLACE "_" "-" probe ${ARG_MACRO})
  string(TOLOWER ${probe} probe)
  add_executable(${probe}-baseline ${ARG_BASELINE_SOURCE})
  target_link_libraries(${probe}-baseline PRIVATE ${ARG_BASELINE_LIB})
  add_executable(${probe}-rangemap ${ARG_RANGEMAP_SOURCE})
  target_link_libraries(${probe}-rangemap PRIVATE ${ARG_RANGEMAP_LIB})
  rangemap_set_warnings(${probe}-baseline)
  rangemap_set_warnings(${probe}-rangemap)
  rangemap_add_bench(${name} SOURCES ${name}.cpp LIBS ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE ${ARG_MACRO}_BASELINE="$<TARGET_FILE:${probe}-baseline>"
                             ${ARG_MACRO}_RANGEMAP="$<TARGET_FILE:${probe}-rangemap>")
  add_dependencies(${name} ${probe}-baseline ${probe}-rangemap)
endfunction()

# Image decoding, in process and as fresh processes, against OpenCV's imgcodecs.
rangemap_add_probed_bench(bench_image_files MACRO DECODE_PNG
  BASELINE_SOURCE probes/decode_png_opencv.cpp BASELINE_LIB opencv_imgcodecs
  RANGEMAP_SOURCE probes/decode_png_rangemap.cpp RANGEMAP_LIB rangemap::files
  LIBS rangemap::maps rangemap::observation opencv_imgcodecs)

# .pcd writing, in process and as fresh processes, against PCL's PCDWriter.
rangemap_add_probed_bench(bench_pcd_files MACRO WRITE_PCD
  BASELINE_SOURCE probes/write_pcd_pcl.cpp BASELINE_LIB rangemap::pcl_io
  RANGEMAP_SOURCE probes/write_pcd_rangemap.cpp RANGEMAP_LIB rangemap::maps_io
  LIBS rangemap::maps_io rangemap::observation rangemap::pcl_io opencv_imgcodecs)

# The Python module beside the C++ calls it wraps, through an embedded interpreter running the
# package of this build tree.
if(RANGEMAP_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Embed)
  find_package(pybind11 2.6 CONFIG REQUIRED)
  rangemap_add_bench(bench_python
    SOURCES bench_python.cpp
    LIBS rangemap::integration rangemap::observation_io pybind11::embed)
  target_compile_options(bench_python PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  target_compile_definitions(bench_python PRIVATE RANGEMAP_PYTHON_DIR="${CMAKE_BINARY_DIR}/python")
  add_dependencies(bench_python rangemap_python_package)
endif()
