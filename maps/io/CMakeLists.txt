# The 3D view's script (src/html/view.js), embedded in the library as a string.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/src/html/view.js RANGEMAP_HTML_VIEW_SCRIPT)
configure_file(src/html/HtmlViewScript.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/HtmlViewScript.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/html/view.js)

rangemap_add_library(maps_io SOURCES
  src/HtmlView.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/HtmlViewScript.cpp
  src/MapView.cpp
  src/OctreeFileCheck.cpp
  src/MaximumLikelihoodPrune.cpp
  src/OctreeFiles.cpp
  src/PcdFile.cpp
  src/PcdReader.cpp
  src/PlyFile.cpp
  src/PlyReader.cpp
  src/PreviewPng.cpp
  src/VdbFile.cpp
  src/VdbReader.cpp
  src/VdbReaderChild.cpp
  src/VdbModuleLoader.cpp
  src/VoxelMapBt.cpp
  src/OctreeFragments.cpp
  src/OctreeMerge.cpp
  src/OctreeMapSet.cpp)
target_link_libraries(rangemap_maps_io
  PUBLIC rangemap::maps rangemap::files
  PRIVATE liblzf::liblzf opencv_imgproc nlohmann_json::nlohmann_json TBB::tbb ${CMAKE_DL_LIBS})

# OpenVDB's half of .vdb files, a module that maps_io loads on the first .vdb (VdbModule.h says
# why): built with maps_io, beside it in the build tree and in lib/rangemap when installed.
add_library(rangemap_vdb_module MODULE src/VdbGrids.cpp)
set_target_properties(rangemap_vdb_module PROPERTIES OUTPUT_NAME rangemap_vdb PREFIX lib SUFFIX .so
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/rangemap)
# Default visibility: OpenVDB's headers instantiate statics (grid type names, the registry) that
# must resolve to the one copy in libopenvdb; hidden copies in the module crash it.
target_compile_features(rangemap_vdb_module PRIVATE cxx_std_20)
target_include_directories(rangemap_vdb_module PRIVATE $<TARGET_PROPERTY:rangemap_core,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(rangemap_vdb_module PRIVATE OpenVDB::openvdb)
rangemap_set_warnings(rangemap_vdb_module)
if(NOT (RANGEMAP_SANITIZE OR RANGEMAP_SANITIZE_THREAD OR RANGEMAP_BUILD_FUZZERS))
  # A symbol of rangemap's left undefined would only show when the module is loaded.
  target_link_options(rangemap_vdb_module PRIVATE -Wl,--no-undefined)
endif()
add_dependencies(rangemap_maps_io rangemap_vdb_module)
target_compile_definitions(rangemap_maps_io PRIVATE
  RANGEMAP_VDB_MODULE_BUILD_PATH="$<TARGET_FILE:rangemap_vdb_module>"
  RANGEMAP_VDB_MODULE_INSTALL_PATH="${CMAKE_INSTALL_FULL_LIBDIR}/rangemap/librangemap_vdb.so")
install(TARGETS rangemap_vdb_module LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/rangemap)
