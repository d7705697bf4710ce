find_package(TBB REQUIRED)
rangemap_add_library(maps SOURCES
  src/ColourOctree.cpp
  src/OccupancyOctree.cpp
  src/PointCloudMap.cpp
  src/VoxelCloud.cpp
  src/VoxelMap.cpp
  src/EndVoxels.cpp
  src/RayKernels.cpp
  src/OctoMapUpdate.cpp)
target_link_libraries(rangemap_maps
  PUBLIC rangemap::observation rangemap::octomap Eigen3::Eigen
  PRIVATE TBB::tbb)
add_subdirectory(io)
