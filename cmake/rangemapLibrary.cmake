include(GNUInstallDirs)

# Adds a library target of one project folder: rangemap_<name>, exported as rangemap::<name>.
function(rangemap_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  add_library(rangemap_${name} ${ARG_SOURCES})
  add_library(rangemap::${name} ALIAS rangemap_${name})
  set_target_properties(rangemap_${name} PROPERTIES EXPORT_NAME ${name})
  target_compile_features(rangemap_${name} PUBLIC cxx_std_20)
  target_include_directories(rangemap_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  rangemap_set_warnings(rangemap_${name})
  install(TARGETS rangemap_${name} EXPORT rangemap_${name}Targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
