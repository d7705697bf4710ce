rangemap_add_library(integration SOURCES
  src/DepthImageInsertion.cpp
  src/ReadWriteLock.cpp
  src/KeptBlobs.cpp
  src/RemappableMap.cpp
  src/ScanBuilder.cpp)
target_link_libraries(rangemap_integration PUBLIC rangemap::maps rangemap::observation TBB::tbb PRIVATE rangemap::zstd)
