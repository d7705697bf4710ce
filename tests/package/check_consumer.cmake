file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# Every component, as a SLAM system linking the integration and the exporters would.
run(${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR}/consumer -B ${WORK_DIR}/build -G ${GENERATOR}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/consumer ${WORK_DIR})
# OpenVDB and OpenCV imgproc are maps_io's modules, loaded when a .vdb or a preview is first
# asked for: a program linking every component must not load them at start-up.
run(ldd ${WORK_DIR}/build/consumer)
string(REGEX MATCH "[^ \t]*(openvdb|opencv_imgproc|opencv_imgcodecs)[^ \t]*" unwanted "${last_output}")
if(unwanted)
  message(FATAL_ERROR "the consumer loads ${unwanted} at start-up:\n${last_output}")
endif()
message(STATUS "consumer built and ran against ${prefix}")

# The maps component alone, with OpenCV, libpng and zlib out of reach: configuring fails if the
# package asks for them; the link line and the binary's libraries must not name an image library.
run(${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR}/maps_consumer -B ${WORK_DIR}/maps_build -G ${GENERATOR}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_DISABLE_FIND_PACKAGE_OpenCV=ON -DCMAKE_DISABLE_FIND_PACKAGE_PNG=ON -DCMAKE_DISABLE_FIND_PACKAGE_ZLIB=ON
    -DCMAKE_DISABLE_FIND_PACKAGE_PkgConfig=ON)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/maps_build --verbose)
set(link_line "${last_output}")
string(REGEX MATCH "[^ ]*(opencv|png|jpeg|deflate|zstd|libz\\.|-lz |lzf|rangemap_observation|rangemap_files)[^ ]*" unwanted "${link_line}")
if(unwanted)
  message(FATAL_ERROR "rangemap::maps alone links ${unwanted}:\n${link_line}")
endif()
run(ldd ${WORK_DIR}/maps_build/maps_consumer)
string(REGEX MATCH "[^ \t]*(opencv|png|jpeg|deflate|zstd|libz\\.so)[^ \t]*" unwanted "${last_output}")
if(unwanted)
  message(FATAL_ERROR "the maps-only consumer loads ${unwanted}:\n${last_output}")
endif()
run(${WORK_DIR}/maps_build/maps_consumer)
message(STATUS "maps-only consumer built without OpenCV or image libraries")
