# The third-party packages rangemap's libraries link against. Included both by the build tree
# and by the installed rangemapConfig.cmake, so the two can never disagree.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
# Image files are read with libpng and libjpeg-turbo directly (see ImageFiles.h for why).
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)

# libzstd ships no CMake package in Debian 12; pkg-config knows it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(RANGEMAP_ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)
pkg_check_modules(RANGEMAP_TURBOJPEG REQUIRED IMPORTED_TARGET GLOBAL libturbojpeg)
pkg_check_modules(RANGEMAP_DEFLATE REQUIRED IMPORTED_TARGET GLOBAL libdeflate)
if(NOT TARGET rangemap::deflate)
  add_library(rangemap::deflate INTERFACE IMPORTED GLOBAL)
  target_link_libraries(rangemap::deflate INTERFACE PkgConfig::RANGEMAP_DEFLATE)
endif()
if(NOT TARGET rangemap::turbojpeg)
  add_library(rangemap::turbojpeg INTERFACE IMPORTED GLOBAL)
  target_link_libraries(rangemap::turbojpeg INTERFACE PkgConfig::RANGEMAP_TURBOJPEG)
endif()
if(NOT TARGET rangemap::zstd)
  add_library(rangemap::zstd INTERFACE IMPORTED GLOBAL)
  target_link_libraries(rangemap::zstd INTERFACE PkgConfig::RANGEMAP_ZSTD)
endif()

# OctoMap exports un-namespaced targets (octomap, octomath); wrap them once here so the rest of
# the project and its consumers only ever see rangemap::octomap.
find_package(octomap REQUIRED)
if(NOT TARGET rangemap::octomap)
  add_library(rangemap::octomap INTERFACE IMPORTED GLOBAL)
  target_link_libraries(rangemap::octomap INTERFACE octomap octomath)
endif()


# LZF, for binary_compressed .pcd files (maps/io), as PCL compresses them.
find_package(liblzf REQUIRED)
