# The 3D view's script (src/html/view.js), embedded in the library as a string.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/src/html/view.js RANGEMAP_HTML_VIEW_SCRIPT)
configure_file(src/html/HtmlViewScript.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/HtmlViewScript.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/html/view.js)

rangemap_add_library(maps_io SOURCES
  src/HtmlView.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/HtmlViewScript.cpp
  src/MapView.cpp
  src/OctreeFileCheck.cpp
  src/OctreeFiles.cpp
  src/PcdFile.cpp
  src/PcdReader.cpp
  src/PlyFile.cpp
  src/PlyReader.cpp
  src/PreviewPng.cpp
  src/VdbFile.cpp
  src/VdbReader.cpp
  src/VdbReaderChild.cpp
  src/VoxelMapBt.cpp
  src/OctreeFragments.cpp
  src/OctreeMerge.cpp
  src/OctreeMapSet.cpp)
target_link_libraries(rangemap_maps_io
  PUBLIC rangemap::maps rangemap::files
  PRIVATE liblzf::liblzf opencv_imgproc OpenVDB::openvdb nlohmann_json::nlohmann_json)
