# Example programs, built with the apps and run by tests (tests/apps).
add_executable(live_mapping slam/live_mapping.cpp)
target_link_libraries(live_mapping PRIVATE rangemap::integration rangemap::maps_io rangemap::observation_io)
rangemap_set_warnings(live_mapping)
