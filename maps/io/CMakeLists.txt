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
  src/PreviewModule.cpp
  src/PreviewPng.cpp
  src/VdbFile.cpp
  src/VdbReader.cpp
  src/VdbReaderChild.cpp
  src/VdbModule.cpp
  src/ModuleLoader.cpp
  src/VoxelMapBt.cpp
  src/OctreeFragments.cpp
  src/OctreeMerge.cpp
  src/OctreeMapSet.cpp)
target_link_libraries(rangemap_maps_io
  PUBLIC rangemap::maps rangemap::files
  PRIVATE liblzf::liblzf nlohmann_json::nlohmann_json TBB::tbb ${CMAKE_DL_LIBS})

# A module that maps_io loads with dlopen on first use (src/ModuleLoader.h): built with maps_io,
# in the build tree's lib/rangemap and installed to lib/rangemap; maps_io is told both places as
# RANGEMAP_<WHAT>_MODULE_BUILD_PATH and _INSTALL_PATH.
function(rangemap_add_maps_io_module what source)
  string(TOLOWER ${what} name)
  set(target rangemap_${name}_module)
  add_library(${target} MODULE ${source})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME rangemap_${name} PREFIX lib SUFFIX .so
                        LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/rangemap)
  target_compile_features(${target} PRIVATE cxx_std_20)
  target_link_libraries(${target} PRIVATE ${ARGN})
  rangemap_set_warnings(${target})
  if(NOT (RANGEMAP_SANITIZE OR RANGEMAP_SANITIZE_THREAD OR RANGEMAP_BUILD_FUZZERS))
    # A symbol of rangemap's left undefined would only show when the module is loaded.
    target_link_options(${target} PRIVATE -Wl,--no-undefined)
  endif()
  add_dependencies(rangemap_maps_io ${target})
  target_compile_definitions(rangemap_maps_io PRIVATE
    RANGEMAP_${what}_MODULE_BUILD_PATH="$<TARGET_FILE:${target}>"
    RANGEMAP_${what}_MODULE_INSTALL_PATH="${CMAKE_INSTALL_FULL_LIBDIR}/rangemap/librangemap_${name}.so")
  install(TARGETS ${target} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/rangemap)
endfunction()

# OpenVDB's half of .vdb files (VdbModule.h says why). Default visibility: OpenVDB's headers
# instantiate statics (grid type names, the registry) that must resolve to the one copy in
# libopenvdb; hidden copies in the module crash it.
rangemap_add_maps_io_module(VDB src/VdbGrids.cpp OpenVDB::openvdb)
target_include_directories(rangemap_vdb_module PRIVATE $<TARGET_PROPERTY:rangemap_core,INTERFACE_INCLUDE_DIRECTORIES>)

# OpenCV imgproc's drawing of the PNG previews (PreviewModule.h says why).
rangemap_add_maps_io_module(PREVIEW src/PreviewDrawing.cpp opencv_core opencv_imgproc)
set_target_properties(rangemap_preview_module PROPERTIES CXX_VISIBILITY_PRESET hidden)
