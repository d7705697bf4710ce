rangemap_add_library(observation SOURCES
  src/CameraCalibration.cpp
  src/DepthProjection.cpp
  src/ExternalStorageFiles.cpp
  src/IntensityColourSampler.cpp
  src/LazyLoadPath.cpp
  src/Observation2DRangeScan.cpp
  src/Observation3DRangeScan.cpp
  src/ObservationMemoryPool.cpp
  src/ObservationRotatingScan.cpp
  src/ObservationVelodyneScan.cpp
  src/ObservationProjection.cpp
  src/ObservationZone.cpp
  src/ProjectionKernels.cpp
  src/RangeImage.cpp)
target_link_libraries(rangemap_observation
  PUBLIC rangemap::core rangemap::files opencv_core
  PRIVATE Threads::Threads)
# The vector kernels must round exactly like the scalar one: no multiply-add contraction.
set_source_files_properties(src/ProjectionKernels.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
add_subdirectory(io)
