rangemap_add_library(maps_io SOURCES
  src/OctreeFiles.cpp
  src/PcdFile.cpp
  src/PlyFile.cpp
  src/PreviewPng.cpp
  src/VoxelMapBt.cpp)
# The .bt walk shares the maps library's private Morton helpers.
target_include_directories(rangemap_maps_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
target_link_libraries(rangemap_maps_io
  PUBLIC rangemap::maps
  PRIVATE liblzf::liblzf opencv_imgproc)
