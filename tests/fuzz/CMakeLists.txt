# libFuzzer targets (clang only): built by scripts/test.sh in a build of their own.
foreach(target fuzz_rawlog fuzz_trajectory fuzz_image fuzz_sequence)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE rangemap::observation_io)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
foreach(target fuzz_map_files fuzz_vdb)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE rangemap::maps_io)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# fuzz_image holds the PNG fast path to the libpng path, both private to the library.
target_include_directories(fuzz_image PRIVATE ${PROJECT_SOURCE_DIR}/files/src)
