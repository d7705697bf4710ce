rangemap_add_library(maps_io SOURCES
  src/OctreeFileCheck.cpp
  src/OctreeFiles.cpp
  src/PcdFile.cpp
  src/PcdReader.cpp
  src/PlyFile.cpp
  src/PlyReader.cpp
  src/PreviewPng.cpp
  src/VoxelMapBt.cpp)
target_link_libraries(rangemap_maps_io
  PUBLIC rangemap::maps rangemap::files
  PRIVATE liblzf::liblzf opencv_imgproc)
