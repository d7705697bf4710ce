add_executable(project-depth main.cpp)
target_link_libraries(project-depth PRIVATE rangemap::observation opencv_imgcodecs CLI11::CLI11)
rangemap_set_warnings(project-depth)
install(TARGETS project-depth RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
