find_package(GTest REQUIRED)
include(GoogleTest)

# Tests find data through the fixtures (tests/support): the project's own samples, and the shared
# recorded data next to the checkout (optional: tests that need it skip with a message when it is
# absent).
add_library(rangemap_test_support INTERFACE)
target_link_libraries(rangemap_test_support INTERFACE rangemap_fixtures GTest::gtest_main GTest::gmock)

function(rangemap_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE rangemap_test_support ${ARG_LIBS})
  rangemap_set_warnings(${name})
  set(properties TIMEOUT 300 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
  if(ARG_LABELS)
    list(APPEND properties LABELS "${ARG_LABELS}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES ${properties})
endfunction()

add_subdirectory(core)
add_subdirectory(files)
add_subdirectory(observation)
add_subdirectory(observation_io)
add_subdirectory(maps)
add_subdirectory(integration)
add_subdirectory(mrpt)
if(RANGEMAP_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(RANGEMAP_BUILD_PYTHON)
  add_subdirectory(python)
endif()
# The consumer links the installed (instrumented) libraries without the sanitizer runtime, so the
# package check runs in the plain build only.
if(NOT RANGEMAP_SANITIZE)
  add_subdirectory(package)
endif()
