rangemap_add_library(maps_io SOURCES
  src/OctreeFiles.cpp
  src/PcdFile.cpp
  src/PlyFile.cpp
  src/PreviewPng.cpp)
target_link_libraries(rangemap_maps_io
  PUBLIC rangemap::maps
  PRIVATE rangemap::pcl_io opencv_imgcodecs opencv_imgproc)
