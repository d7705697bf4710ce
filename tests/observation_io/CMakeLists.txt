rangemap_add_test(test_observation_io
  SOURCES
    test_rawlog_reader.cpp
    test_rawlog_writer.cpp
    test_scan_graph.cpp
    test_scan_log.cpp
    test_simplemap_reader.cpp
    test_trajectory.cpp
    test_tum_kitti.cpp
  LIBS rangemap::observation_io ZLIB::ZLIB rangemap::zstd rangemap::octomap)
