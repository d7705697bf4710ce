find_package(TBB REQUIRED)
rangemap_add_library(maps SOURCES
  src/ColourOctree.cpp
  src/OccupancyOctree.cpp
  src/PointCloudMap.cpp
  src/VoxelCloud.cpp
  src/VoxelMap.cpp
  src/RayCastInsertion.cpp
  src/BlockPalette.cpp
  src/BlockPool.cpp
  src/VoxelMapQueries.cpp
  src/RenderDepth.cpp
  src/ProjectiveInsertion.cpp
  src/ScanRays.cpp
  src/RayTracing.cpp
  src/ScanUpdates.cpp
  src/EndVoxels.cpp
  src/DistinctEnds.cpp
  src/ScanEndVoxels.cpp
  src/RayKernels.cpp
  src/RayKernelsAvx512.cpp
  src/RayStartsAvx512.cpp
  src/OctoMapUpdate.cpp
  src/OctoMapUpdateOrder.cpp
  src/OctreeRecords.cpp
  src/OctreeTile.cpp)
target_link_libraries(rangemap_maps
  PUBLIC rangemap::core rangemap::octomap Eigen3::Eigen
  PRIVATE TBB::tbb)
add_subdirectory(io)

# The vector ray walkers must repeat OctoMap's scalar arithmetic exactly: no fused multiply-add.
set_source_files_properties(src/RayKernels.cpp src/RayKernelsAvx512.cpp src/RayStartsAvx512.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
