find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc)
rangemap_add_test(test_files
  SOURCES
    test_colour_conversion.cpp
    test_image_files.cpp
    test_png_fast_path.cpp
  LIBS rangemap::files rangemap::core opencv_imgcodecs opencv_imgproc ZLIB::ZLIB PNG::PNG)
# The PNG fast path is held to the library's libpng path, a private function.
target_include_directories(test_files PRIVATE ${PROJECT_SOURCE_DIR}/files/src)
