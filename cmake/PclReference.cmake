# PCL, only for the tests and benchmarks: the reference .pcd reader and writer the exports are
# checked against, and pcl::VoxelGrid, a benchmark's baseline. The libraries never link it (see
# maps/io/src/PcdFile.cpp). Its common and io libraries are found directly: PCL's own package
# config also loads VTK, which on Debian 12 fails (VTK::mpi names MPI::MPI_C) and slows every
# configure.
if(NOT TARGET rangemap::pcl_io)
  find_path(RANGEMAP_PCL_INCLUDE_DIR pcl/io/pcd_io.h
            PATH_SUFFIXES pcl-1.15 pcl-1.14 pcl-1.13 pcl-1.12 pcl-1.11 pcl-1.10 REQUIRED)
  find_library(RANGEMAP_PCL_COMMON_LIBRARY pcl_common REQUIRED)
  find_library(RANGEMAP_PCL_IO_LIBRARY pcl_io REQUIRED)
  add_library(rangemap::pcl_io INTERFACE IMPORTED GLOBAL)
  set_target_properties(rangemap::pcl_io PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${RANGEMAP_PCL_INCLUDE_DIR}")
  target_link_libraries(rangemap::pcl_io INTERFACE ${RANGEMAP_PCL_IO_LIBRARY} ${RANGEMAP_PCL_COMMON_LIBRARY} Eigen3::Eigen)
endif()
