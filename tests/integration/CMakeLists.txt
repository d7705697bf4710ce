find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
rangemap_add_test(test_integration
  SOURCES
    test_insert_observation.cpp
    test_batch_insert.cpp
  LIBS rangemap::integration opencv_imgcodecs)
