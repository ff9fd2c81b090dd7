add_library(hslam_apps
  argument_parser.cpp
  command_support.cpp
  info_command.cpp
  simulate_command.cpp
  map_command.cpp
  map_methods.cpp
  back_end_outputs.cpp
  refine_command.cpp
  run_outputs.cpp
  interrupt.cpp
  output_transaction.cpp
  html_report.cpp
  evaluate_command.cpp
  compare_command.cpp
  compare_runs.cpp
  compare_outputs.cpp
  localize_command.cpp
  config.cpp
  config_command.cpp
  progress.cpp
)
target_include_directories(hslam_apps PUBLIC ${PROJECT_SOURCE_DIR})
# The version of project(), in --version and every report.json.
target_compile_definitions(hslam_apps PUBLIC HSLAM_VERSION="${PROJECT_VERSION}")
target_link_libraries(hslam_apps PUBLIC hslam_core hslam_bag hslam_mapping hslam_frontend hslam_backend hslam_evaluation)
# compare reads the runs' report.json (JSON is YAML) with yaml-cpp; config reads the
# configuration files.
target_link_libraries(hslam_apps PRIVATE ${HSLAM_YAML_TARGET})

add_executable(hslam hslam_main.cpp)
target_link_libraries(hslam PRIVATE hslam_apps)
