hslam_add_test_suite(apps_tests
  argument_parser_test.cpp
  html_report_test.cpp
  config_test.cpp
  run_outputs_test.cpp
  back_end_outputs_test.cpp
  output_transaction_test.cpp
  interrupt_test.cpp
  compare_runs_test.cpp
  config_option_test.cpp
)
# config_test reads the shipped configuration files under data/config.
target_compile_definitions(apps_tests PRIVATE HSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Some tests run the hslam binary (its output folders, signals, compare's runs).
add_dependencies(apps_tests hslam)
