find_package(benchmark REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)

function(rangemap_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE RANGEMAP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  rangemap_set_warnings(${name})
endfunction()

rangemap_add_bench(bench_projection
  SOURCES bench_projection.cpp
  LIBS rangemap::maps opencv_imgcodecs)

rangemap_add_bench(bench_octree
  SOURCES bench_octree.cpp
  LIBS rangemap::maps opencv_imgcodecs)

# pcl::VoxelGrid is only the baseline of a benchmark: its library is found here, not for the project.
find_library(RANGEMAP_BENCH_PCL_FILTERS pcl_filters)
if(RANGEMAP_BENCH_PCL_FILTERS)
  rangemap_add_bench(bench_voxel_map
    SOURCES bench_voxel_map.cpp
    LIBS rangemap::maps rangemap::pcl_io ${RANGEMAP_BENCH_PCL_FILTERS} opencv_imgcodecs)
endif()

# map-build end to end: needs the app, and the shared TUM frames at run time.
if(TARGET map-build)
  get_filename_component(RANGEMAP_BENCH_SHARED_DATA ${PROJECT_SOURCE_DIR}/../shared/data ABSOLUTE)
  rangemap_add_bench(bench_map_build
    SOURCES bench_map_build.cpp
    LIBS rangemap::observation_io rangemap::octomap opencv_imgcodecs)
  target_compile_definitions(bench_map_build PRIVATE MAP_BUILD="$<TARGET_FILE:map-build>"
                             RANGEMAP_SHARED_DATA_DIR="${RANGEMAP_BENCH_SHARED_DATA}")
  add_dependencies(bench_map_build map-build)
endif()

# Image decoding, in process and as fresh processes (the probes) to count codec start-up.
add_executable(decode-png-opencv probes/decode_png_opencv.cpp)
target_link_libraries(decode-png-opencv PRIVATE opencv_imgcodecs)
add_executable(decode-png-rangemap probes/decode_png_rangemap.cpp)
target_link_libraries(decode-png-rangemap PRIVATE rangemap::observation)
rangemap_set_warnings(decode-png-opencv)
rangemap_set_warnings(decode-png-rangemap)
rangemap_add_bench(bench_image_files
  SOURCES bench_image_files.cpp
  LIBS rangemap::maps opencv_imgcodecs)
target_compile_definitions(bench_image_files PRIVATE DECODE_PNG_OPENCV="$<TARGET_FILE:decode-png-opencv>"
                           DECODE_PNG_RANGEMAP="$<TARGET_FILE:decode-png-rangemap>")
add_dependencies(bench_image_files decode-png-opencv decode-png-rangemap)

# .pcd writing, in process and as fresh processes (the probes) to count PCL's start-up.
add_executable(write-pcd-pcl probes/write_pcd_pcl.cpp)
target_link_libraries(write-pcd-pcl PRIVATE rangemap::pcl_io)
add_executable(write-pcd-rangemap probes/write_pcd_rangemap.cpp)
target_link_libraries(write-pcd-rangemap PRIVATE rangemap::maps_io)
rangemap_set_warnings(write-pcd-pcl)
rangemap_set_warnings(write-pcd-rangemap)
rangemap_add_bench(bench_pcd_files
  SOURCES bench_pcd_files.cpp
  LIBS rangemap::maps_io rangemap::pcl_io opencv_imgcodecs)
target_compile_definitions(bench_pcd_files PRIVATE WRITE_PCD_PCL="$<TARGET_FILE:write-pcd-pcl>"
                           WRITE_PCD_RANGEMAP="$<TARGET_FILE:write-pcd-rangemap>")
add_dependencies(bench_pcd_files write-pcd-pcl write-pcd-rangemap)
