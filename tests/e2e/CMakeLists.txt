hslam_add_test_suite(e2e_tests
  bad_input_test.cpp
  map_command_test.cpp
  map_report_test.cpp
  simulate_command_test.cpp
  evaluate_command_test.cpp
  radish_accuracy_test.cpp
  building_suite_accuracy_test.cpp
  random_world_accuracy_test.cpp
  localization_accuracy_test.cpp
  interrupt_test.cpp
  hostile_input_test.cpp
  compare_command_test.cpp
  localize_command_test.cpp
  determinism_test.cpp
  refine_command_test.cpp
)
add_dependencies(e2e_tests hslam)
