find_package(CLI11 REQUIRED)
add_subdirectory(project-depth)
add_subdirectory(map-build)
add_subdirectory(synth-city)
