hslam_add_test_suite(frontend_tests
  polar_scan_matcher_test.cpp
  polar_scan_test.cpp
  laser_odometry_test.cpp
  motion_model_test.cpp
  fused_prediction_test.cpp
  particle_set_test.cpp
)
