find_package(OpenCV REQUIRED COMPONENTS core imgcodecs calib3d)
rangemap_add_test(test_observation
  SOURCES
    test_pose3d.cpp
    test_projection.cpp
    test_projection_threads.cpp
    test_undistortion.cpp
    test_colour.cpp
    test_external_storage.cpp
    test_zone.cpp
    test_calibration.cpp
    test_observation_misc.cpp
    test_real_depth_frame.cpp
  LIBS rangemap::observation opencv_imgcodecs opencv_calib3d ZLIB::ZLIB rangemap::zstd PNG::PNG)
# White-box tests of the observation library's projection kernels.
target_include_directories(test_observation PRIVATE ${PROJECT_SOURCE_DIR}/observation/src)
