add_executable(synth-city City.cpp Lidar.cpp main.cpp)
target_link_libraries(synth-city PRIVATE rangemap::core rangemap::files CLI11::CLI11 Eigen3::Eigen)
rangemap_set_warnings(synth-city)
install(TARGETS synth-city RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
