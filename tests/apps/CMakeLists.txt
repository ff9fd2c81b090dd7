hslam_add_test_suite(apps_tests
  argument_parser_test.cpp
)
