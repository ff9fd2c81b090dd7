hslam_add_test_suite(evaluation_tests
  relations_test.cpp
  trajectory_metrics_test.cpp
  shared_logs_metric_test.cpp
  plots_test.cpp
)
