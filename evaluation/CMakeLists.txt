add_library(hslam_evaluation
  relations.cpp
  trajectory_metrics.cpp
  plots.cpp
  metrics_json.cpp
)
target_include_directories(hslam_evaluation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hslam_evaluation PUBLIC hslam_core hslam_opencv)
