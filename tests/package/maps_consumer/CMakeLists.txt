cmake_minimum_required(VERSION 3.22)
project(rangemap_maps_consumer LANGUAGES CXX)
# A SLAM system that wants only the maps: OpenCV, the image codecs and zlib are disabled here
# (check_consumer.cmake), so this fails if rangemap's maps component asks for any of them.
find_package(rangemap REQUIRED COMPONENTS maps)
foreach(unwanted rangemap::observation rangemap::files rangemap::integration opencv_core PNG::PNG ZLIB::ZLIB)
  if(TARGET ${unwanted})
    message(FATAL_ERROR "find_package(rangemap COMPONENTS maps) defined ${unwanted}")
  endif()
endforeach()
add_executable(maps_consumer main.cpp)
target_link_libraries(maps_consumer PRIVATE rangemap::maps)
