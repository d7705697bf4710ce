# The Python module: rangemap._rangemap (pybind11), wrapped by the pure-Python package in
# python/rangemap. The build tree holds an importable package in ${RANGEMAP_PYTHON_PACKAGE_DIR}
# (PYTHONPATH=<build>/python); `cmake --install` puts it into the interpreter's site folder.
# Debian's interpreter unless told otherwise: python3-numpy, python3-pytest and python3-open3d are
# installed for it (a pyenv or conda python3 earlier in PATH has none of them).
# A cache entry, so that tests/python and bench/ run the same interpreter.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter the module is built for")
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy" RESULT_VARIABLE numpy_missing OUTPUT_QUIET ERROR_QUIET)
if(numpy_missing)
  message(FATAL_ERROR "${Python_EXECUTABLE} cannot import numpy, which the Python module needs at run time: install "
                      "python3-numpy, pass -DPython_EXECUTABLE=<a python with numpy>, or -DRANGEMAP_BUILD_PYTHON=OFF")
endif()
find_package(pybind11 2.6 CONFIG REQUIRED)

set(RANGEMAP_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/rangemap CACHE INTERNAL "")

# Where `cmake --install` puts the package, relative to the install prefix: the interpreter's own
# platlib scheme (Debian's posix_local maps /usr/local to lib/python3.N/dist-packages).
if(NOT DEFINED RANGEMAP_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python_EXECUTABLE} -c
      "import sysconfig; p = sysconfig.get_path('platlib', vars={'platbase': '@', 'base': '@'}); p = p[2:]; print(p[6:] if p.startswith('local/') else p)"
    OUTPUT_VARIABLE python_platlib OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
  set(RANGEMAP_PYTHON_INSTALL_DIR ${python_platlib} CACHE PATH "Python package folder, relative to the install prefix")
endif()

# NO_EXTRAS: no link-time optimisation (GCC 12's LTO pass reports false -Wstringop-overflow in
# libstdc++ and links serially); the hot paths are in the static libraries, compiled -O3 already.
pybind11_add_module(rangemap_python MODULE NO_EXTRAS
  src/Module.cpp
  src/Arrays.cpp
  src/CoreBindings.cpp
  src/ObservationBindings.cpp
  src/PlanarScanBindings.cpp
  src/OptionsBindings.cpp
  src/MapBindings.cpp
  src/QueryBindings.cpp
  src/InsertBindings.cpp
  src/FileBindings.cpp
  src/ReaderBindings.cpp
  src/RemapBindings.cpp
  src/MapSetBindings.cpp)
set_target_properties(rangemap_python PROPERTIES
  OUTPUT_NAME _rangemap
  LIBRARY_OUTPUT_DIRECTORY ${RANGEMAP_PYTHON_PACKAGE_DIR})
target_link_libraries(rangemap_python PRIVATE
  rangemap::integration rangemap::maps_io rangemap::observation_io TBB::tbb)
rangemap_set_warnings(rangemap_python)
# pybind11's Eigen caster assigns a fixed-size matrix built as Type(rows, cols), which GCC 12
# reports as maybe-uninitialized at -O3 (a false positive inside pybind11/eigen/matrix.h).
target_compile_options(rangemap_python PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)

# The pure-Python part and the type stubs, made from the compiled module's own signatures.
set(package_sources __init__.py o3d.py py.typed)
set(package_copies)
foreach(f IN LISTS package_sources)
  add_custom_command(OUTPUT ${RANGEMAP_PYTHON_PACKAGE_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/rangemap/${f} ${RANGEMAP_PYTHON_PACKAGE_DIR}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rangemap/${f})
  list(APPEND package_copies ${RANGEMAP_PYTHON_PACKAGE_DIR}/${f})
endforeach()
add_custom_command(OUTPUT ${RANGEMAP_PYTHON_PACKAGE_DIR}/_rangemap.pyi
  COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/make_stubs.py
          --package-dir ${CMAKE_CURRENT_BINARY_DIR} --out ${RANGEMAP_PYTHON_PACKAGE_DIR}/_rangemap.pyi
  DEPENDS rangemap_python ${package_copies} ${CMAKE_CURRENT_SOURCE_DIR}/tools/make_stubs.py
  COMMENT "Type stubs of rangemap._rangemap")
add_custom_target(rangemap_python_package ALL DEPENDS ${package_copies} ${RANGEMAP_PYTHON_PACKAGE_DIR}/_rangemap.pyi)

install(TARGETS rangemap_python LIBRARY DESTINATION ${RANGEMAP_PYTHON_INSTALL_DIR}/rangemap COMPONENT python)
install(FILES ${package_copies} ${RANGEMAP_PYTHON_PACKAGE_DIR}/_rangemap.pyi
        DESTINATION ${RANGEMAP_PYTHON_INSTALL_DIR}/rangemap COMPONENT python)
# The modules maps_io loads on first use (.vdb files, previews) go beside the extension, where the
# loader looks first: the package is whole without the libraries' own install.
install(TARGETS rangemap_vdb_module rangemap_preview_module LIBRARY DESTINATION ${RANGEMAP_PYTHON_INSTALL_DIR}/rangemap
        COMPONENT python)
