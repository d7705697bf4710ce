rangemap_add_library(observation_io SOURCES
  src/KittiSequence.cpp
  src/MrptArchive.cpp
  src/MrptClasses.cpp
  src/MrptImage.cpp
  src/MrptMotion.cpp
  src/MrptObservations.cpp
  src/MrptObjects.cpp
  src/MrptPosePdf.cpp
  src/MrptPointCloud.cpp
  src/MrptRotatingScan.cpp
  src/MrptVelodyne.cpp
  src/RawlogReader.cpp
  src/RawlogWriter.cpp
  src/ScanGraphFrame.cpp
  src/ScanGraphReader.cpp
  src/ScanLogReader.cpp
  src/SimplemapReader.cpp
  src/Trajectory.cpp
  src/TumRgbdFolder.cpp)
target_link_libraries(rangemap_observation_io
  PUBLIC rangemap::observation
  PRIVATE ZLIB::ZLIB)
# octomath's float arithmetic, operation for operation: no fused multiply-adds.
set_source_files_properties(src/ScanGraphFrame.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
