include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(RANGEMAP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/rangemap)

# One export set a library, so that find_package(rangemap COMPONENTS ...) loads only those asked
# for and what they stand on.
foreach(component IN LISTS RANGEMAP_COMPONENTS)
  install(EXPORT rangemap_${component}Targets
          NAMESPACE rangemap::
          FILE rangemap_${component}Targets.cmake
          DESTINATION ${RANGEMAP_CMAKE_DIR})
endforeach()

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/rangemapConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/rangemapConfig.cmake
                              INSTALL_DESTINATION ${RANGEMAP_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rangemapConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rangemapConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/rangemapConfigVersion.cmake
              ${CMAKE_CURRENT_LIST_DIR}/rangemapDependencies.cmake
        DESTINATION ${RANGEMAP_CMAKE_DIR})
