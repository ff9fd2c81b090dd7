hslam_add_test_suite(mapping_tests
  occupancy_grid_test.cpp
  likelihood_field_test.cpp
  local_distance_map_test.cpp
  ray_casting_test.cpp
  map_io_test.cpp
  map_image_test.cpp
)
