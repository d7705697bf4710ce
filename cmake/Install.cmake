include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(RANGEMAP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/rangemap)

install(EXPORT rangemapTargets
        NAMESPACE rangemap::
        DESTINATION ${RANGEMAP_CMAKE_DIR})

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/rangemapConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/rangemapConfig.cmake
                              INSTALL_DESTINATION ${RANGEMAP_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rangemapConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rangemapConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/rangemapConfigVersion.cmake
              ${CMAKE_CURRENT_LIST_DIR}/rangemapDependencies.cmake
        DESTINATION ${RANGEMAP_CMAKE_DIR})
