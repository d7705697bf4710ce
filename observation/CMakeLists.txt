rangemap_add_library(observation SOURCES
  src/AtomicFile.cpp
  src/CameraCalibration.cpp
  src/CompressedInputFile.cpp
  src/DepthProjection.cpp
  src/ExternalStorageFiles.cpp
  src/FileError.cpp
  src/ImageFiles.cpp
  src/IntensityColourSampler.cpp
  src/LazyLoadPath.cpp
  src/Observation3DRangeScan.cpp
  src/ObservationMemoryPool.cpp
  src/ObservationProjection.cpp
  src/ObservationZone.cpp
  src/PngFastPath.cpp
  src/Pose3D.cpp
  src/ProjectionKernels.cpp
  src/RangeImage.cpp
  src/TCamera.cpp)
target_link_libraries(rangemap_observation
  PUBLIC Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc PNG::PNG rangemap::deflate rangemap::turbojpeg ZLIB::ZLIB rangemap::zstd Threads::Threads)
# The vector kernels must round exactly like the scalar one: no multiply-add contraction.
set_source_files_properties(src/ProjectionKernels.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
add_subdirectory(io)
