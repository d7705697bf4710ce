rangemap_add_library(observation SOURCES
  src/AtomicFile.cpp
  src/CameraCalibration.cpp
  src/CompressedInputFile.cpp
  src/DepthProjection.cpp
  src/ExternalStorageFiles.cpp
  src/FileError.cpp
  src/LazyLoadPath.cpp
  src/Observation3DRangeScan.cpp
  src/ObservationMemoryPool.cpp
  src/ObservationProjection.cpp
  src/ObservationZone.cpp
  src/Pose3D.cpp
  src/RangeImage.cpp
  src/TCamera.cpp)
target_link_libraries(rangemap_observation
  PUBLIC Eigen3::Eigen opencv_core
  PRIVATE ZLIB::ZLIB rangemap::zstd Threads::Threads)
