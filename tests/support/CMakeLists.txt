# The inputs tests and benchmarks share: the shipped TUM frames as images, observations and
# scans, synthetic scenes, KITTI scans from the shared data, OctoMap clouds. Header-only, and
# free of GoogleTest, so that a benchmark measures exactly what a test checks.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
get_filename_component(RANGEMAP_SHARED_DATA_DIR ${PROJECT_SOURCE_DIR}/../shared/data ABSOLUTE)
add_library(rangemap_fixtures INTERFACE)
target_include_directories(rangemap_fixtures INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(rangemap_fixtures INTERFACE
  RANGEMAP_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  RANGEMAP_SHARED_DATA_DIR="${RANGEMAP_SHARED_DATA_DIR}")
target_link_libraries(rangemap_fixtures INTERFACE rangemap::maps rangemap::observation opencv_core opencv_imgcodecs)
