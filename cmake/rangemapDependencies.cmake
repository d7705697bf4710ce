# The third-party packages each rangemap library links against, one macro call a library.
# Included both by the build tree (every library) and by the installed rangemapConfig.cmake
# (only the requested components and what they stand on), so the two can never disagree.
include(CMakeFindDependencyMacro)

# find_dependency in an installed package's config (RANGEMAP_CONFIG_MODE, set there), so that a
# missing package makes find_package(rangemap) fail with a message; find_package(... REQUIRED)
# in the build tree, where find_dependency's return() would silently end the configure.
macro(rangemap_find_package)
  if(RANGEMAP_CONFIG_MODE)
    find_dependency(${ARGN})
  else()
    find_package(${ARGN} REQUIRED)
  endif()
endmacro()

# rangemap's libraries in dependency order, each after everything it links.
set(RANGEMAP_COMPONENTS core files observation observation_io maps maps_io integration)
set(RANGEMAP_COMPONENT_DEPENDS_core "")
set(RANGEMAP_COMPONENT_DEPENDS_files "")
set(RANGEMAP_COMPONENT_DEPENDS_observation core files)
set(RANGEMAP_COMPONENT_DEPENDS_observation_io observation)
set(RANGEMAP_COMPONENT_DEPENDS_maps core)
set(RANGEMAP_COMPONENT_DEPENDS_maps_io maps files)
set(RANGEMAP_COMPONENT_DEPENDS_integration maps observation)

# A pkg-config module wrapped once as rangemap::<name> (libzstd, libturbojpeg and libdeflate
# ship no CMake package in Debian 12).
macro(rangemap_find_pkg_config name module)
  if(NOT TARGET rangemap::${name})
    rangemap_find_package(PkgConfig)
    pkg_check_modules(RANGEMAP_PC_${name} REQUIRED IMPORTED_TARGET GLOBAL ${module})
    add_library(rangemap::${name} INTERFACE IMPORTED GLOBAL)
    target_link_libraries(rangemap::${name} INTERFACE PkgConfig::RANGEMAP_PC_${name})
  endif()
endmacro()

# Debian's libopenvdb-dev ships a find module (with a FindTBB.cmake of its own beside it), not a
# package config, and the module sets BUILD_SHARED_LIBS ON in its caller's scope: it is run in a
# function of its own, with its folder on the module path for that call only, so that neither
# leaks out (its imported targets belong to the calling directory all the same).
function(rangemap_find_openvdb)
  if(TARGET OpenVDB::openvdb)
    return()
  endif()
  find_path(RANGEMAP_OPENVDB_MODULE_DIR FindOpenVDB.cmake
            PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB /usr/lib/cmake/OpenVDB /usr/local/lib/cmake/OpenVDB
            NO_DEFAULT_PATH)
  list(APPEND CMAKE_MODULE_PATH "${RANGEMAP_OPENVDB_MODULE_DIR}")
  rangemap_find_package(OpenVDB)
endfunction()

macro(rangemap_find_dependencies_of component)
  if("${component}" STREQUAL "core")
    rangemap_find_package(Eigen3 3.3 NO_MODULE)
  elseif("${component}" STREQUAL "files")
    # Images are read with libpng and libjpeg-turbo directly (see ImageFiles.h for why).
    rangemap_find_package(OpenCV COMPONENTS core)
    rangemap_find_package(PNG)
    rangemap_find_package(ZLIB)
    rangemap_find_pkg_config(zstd libzstd)
    rangemap_find_pkg_config(turbojpeg libturbojpeg)
    rangemap_find_pkg_config(deflate libdeflate)
  elseif("${component}" STREQUAL "observation")
    rangemap_find_package(OpenCV COMPONENTS core)
    rangemap_find_package(Threads)
  elseif("${component}" STREQUAL "observation_io")
    rangemap_find_package(OpenCV COMPONENTS core)
    rangemap_find_package(ZLIB)
  elseif("${component}" STREQUAL "maps")
    rangemap_find_package(Eigen3 3.3 NO_MODULE)
    rangemap_find_package(TBB)
    # OctoMap exports un-namespaced targets (octomap, octomath); wrapped once here so that the
    # project and its consumers only ever see rangemap::octomap.
    rangemap_find_package(octomap)
    if(NOT TARGET rangemap::octomap)
      add_library(rangemap::octomap INTERFACE IMPORTED GLOBAL)
      target_link_libraries(rangemap::octomap INTERFACE octomap octomath)
    endif()
  elseif("${component}" STREQUAL "maps_io")
    # OpenCV imgproc, for drawing the previews: only the module maps_io loads at run time links
    # it, so a project linking an installed rangemap::maps_io does not need it.
    if(RANGEMAP_CONFIG_MODE)
      rangemap_find_package(OpenCV COMPONENTS core)
    else()
      rangemap_find_package(OpenCV COMPONENTS core imgproc)
    endif()
    # LZF, for binary_compressed .pcd files, as PCL compresses them.
    rangemap_find_package(liblzf)
    # OpenVDB, for the voxel map's .vdb: only the module maps_io loads at run time links it, so
    # a project linking an installed rangemap::maps_io does not need it.
    if(NOT RANGEMAP_CONFIG_MODE)
      rangemap_find_openvdb()
    endif()
    # nlohmann-json, for the index of map sets (OctreeMapSet).
    rangemap_find_package(nlohmann_json)
  elseif("${component}" STREQUAL "integration")
    rangemap_find_package(TBB)
    rangemap_find_pkg_config(zstd libzstd)  # the scans a RemappableVoxelMap keeps
  else()
    message(FATAL_ERROR "rangemap: unknown component '${component}'")
  endif()
endmacro()
