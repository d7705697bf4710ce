cmake_minimum_required(VERSION 3.22)
project(rangemap VERSION 0.1.0 LANGUAGES CXX)

# Consumers choose their own build type; this only fills in an unset one for our own builds.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RANGEMAP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RANGEMAP_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(RANGEMAP_BUILD_APPS "Build the command-line applications" ON)
option(RANGEMAP_WERROR "Treat compiler warnings as errors" OFF)
option(RANGEMAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RANGEMAP_BUILD_FUZZERS "Build the libFuzzer targets (clang; instruments every target)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(CompilerOptions)
include(rangemapDependencies)
include(rangemapLibrary)

add_subdirectory(observation)
add_subdirectory(maps)
add_subdirectory(integration)
if(RANGEMAP_BUILD_APPS)
  add_subdirectory(apps)
endif()

if(RANGEMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RANGEMAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(RANGEMAP_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

include(Install)
