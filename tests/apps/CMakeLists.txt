rangemap_add_test(test_map_build
  SOURCES test_map_build.cpp test_map_build_clouds.cpp test_map_build_options.cpp test_map_build_tiles.cpp test_synth_city.cpp
  LIBS rangemap::integration rangemap::observation_io rangemap::maps_io rangemap::pcl_io)
target_compile_definitions(test_map_build PRIVATE MAP_BUILD="$<TARGET_FILE:map-build>" SYNTH_CITY="$<TARGET_FILE:synth-city>")
add_dependencies(test_map_build map-build synth-city)

# The 3D view in headless Chromium (skipped with a message where Chromium is not installed).
rangemap_add_test(test_html_view_browser
  SOURCES test_html_view_browser.cpp
  LIBS rangemap::files rangemap::pcl_io)
target_compile_definitions(test_html_view_browser PRIVATE MAP_BUILD="$<TARGET_FILE:map-build>")
add_dependencies(test_html_view_browser map-build)

# The SLAM example (examples/slam/live_mapping.cpp) on the shipped TUM frames: it exits non-zero
# unless the map after its loop closure equals a rebuild with the corrected poses and the map
# saved, loaded and continued equals one uninterrupted run.
add_test(NAME example.live_mapping
         COMMAND live_mapping ${PROJECT_SOURCE_DIR}/data/tum_rgbd_fr1_rpy_10 ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(example.live_mapping PROPERTIES TIMEOUT 300)

# OpenVDB is loaded by maps_io only for a .vdb (VdbModule.h): map-build must not link it, or
# every run pays its start-up again.
add_test(NAME map-build.links_no_openvdb
         COMMAND sh -c "if readelf -d \"$0\" | grep -q 'libopenvdb'; then echo \"$0 links OpenVDB\"; exit 1; fi" $<TARGET_FILE:map-build>)
