find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
rangemap_add_test(test_maps
  SOURCES
    test_octree_parity.cpp
    test_octree_queries.cpp
    test_ray_properties.cpp
    test_occupancy_map.cpp
    test_voxel_map.cpp
    test_voxel_map_palette.cpp
    test_point_cloud_map.cpp
    test_exports.cpp
    test_end_voxels.cpp
    test_scan_end_voxels.cpp
    test_ray_kernel.cpp
    test_block_bit_set.cpp
    test_octree_files.cpp
    test_cloud_files.cpp
    test_html_view.cpp
    test_render_depth.cpp
    test_voxel_map_from_octree.cpp
    test_vdb_file.cpp
    test_octree_tiles.cpp
    test_octree_map_set.cpp
    test_cast_scan.cpp
  LIBS rangemap::maps rangemap::maps_io rangemap::pcl_io opencv_imgcodecs OpenVDB::openvdb)
# White-box tests of the maps library's internal kernels.
target_include_directories(test_maps PRIVATE ${PROJECT_SOURCE_DIR}/maps/src)
# A map cast from while it grows: also built and run under ThreadSanitizer (label "concurrent").
rangemap_add_test(test_cast_scan_concurrent SOURCES test_cast_scan_concurrent.cpp LIBS rangemap::maps LABELS concurrent)
# The free-voxel marks of walkers on several threads (ThreadBits), under ThreadSanitizer too.
rangemap_add_test(test_thread_bits_concurrent SOURCES test_thread_bits_concurrent.cpp LIBS rangemap::maps TBB::tbb LABELS concurrent)
target_include_directories(test_thread_bits_concurrent PRIVATE ${PROJECT_SOURCE_DIR}/maps/src)
