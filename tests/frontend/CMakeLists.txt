hslam_add_test_suite(frontend_tests
  polar_scan_matcher_test.cpp
  polar_scan_test.cpp
  laser_odometry_test.cpp
)
