hslam_add_test_suite(backend_tests
  pose_graph_2d_test.cpp
  correlative_scan_matcher_test.cpp
  loop_closure_test.cpp
  back_end_test.cpp
  hybrid_slam_test.cpp
  scan_alignment_test.cpp
)
