find_package(TBB REQUIRED)
rangemap_add_library(maps SOURCES
  src/OccupancyOctree.cpp
  src/VoxelMap.cpp
  src/OctoMapUpdate.cpp)
target_link_libraries(rangemap_maps
  PUBLIC rangemap::observation rangemap::octomap Eigen3::Eigen
  PRIVATE TBB::tbb)
