find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
rangemap_add_test(test_integration
  SOURCES
    test_insert_observation.cpp
    test_batch_insert.cpp
    test_remap.cpp
    test_remap_octree.cpp
    test_octree_sensor_model.cpp
    test_free_rays.cpp
    test_exact_points.cpp
  LIBS rangemap::integration rangemap::maps_io rangemap::observation_io opencv_imgcodecs)
# Maps queried while they grow: also built and run under ThreadSanitizer (label "concurrent").
rangemap_add_test(test_live_map SOURCES test_live_map.cpp LIBS rangemap::integration LABELS concurrent)
