rangemap_add_test(test_map_build
  SOURCES test_map_build.cpp test_map_build_options.cpp
  LIBS rangemap::integration rangemap::observation_io rangemap::pcl_io)
target_compile_definitions(test_map_build PRIVATE MAP_BUILD="$<TARGET_FILE:map-build>")
add_dependencies(test_map_build map-build)
