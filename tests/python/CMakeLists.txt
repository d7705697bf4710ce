# The pytest suite of the Python module, one CTest entry per file, against the module of this
# build tree and, for the byte-for-byte comparisons, this build's map-build.
set(python_test_env
  "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
  "RANGEMAP_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
  "RANGEMAP_BUILD_DIR=${CMAKE_BINARY_DIR}"
  "RANGEMAP_PYTHON_INSTALL_DIR=${RANGEMAP_PYTHON_INSTALL_DIR}")
if(TARGET map-build)
  list(APPEND python_test_env "RANGEMAP_MAP_BUILD=$<TARGET_FILE:map-build>")
endif()
file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test_file IN LISTS python_tests)
  get_filename_component(name ${test_file} NAME_WE)
  add_test(NAME python.${name}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider ${test_file}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.${name} PROPERTIES ENVIRONMENT "${python_test_env}" TIMEOUT 600)
endforeach()
