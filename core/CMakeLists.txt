# Poses, cameras, voxel keys, colours and timestamps: the vocabulary observation/ and maps/
# share. Eigen only, so that every other target can stand on it.
rangemap_add_library(core SOURCES
  src/KernelLevel.cpp
  src/Pose3D.cpp
  src/TCamera.cpp
  src/Timestamp.cpp)
target_link_libraries(rangemap_core PUBLIC Eigen3::Eigen)
