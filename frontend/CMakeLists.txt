add_library(hslam_frontend
  psm_options.cpp
  polar_scan.cpp
  polar_scan_matcher.cpp
  odometry_calibration.cpp
  laser_odometry.cpp
  motion_fusion.cpp
  learned_motion_noise.cpp
  motion_model.cpp
  fused_prediction.cpp
  particle_set.cpp
  monte_carlo_localization_options.cpp
  monte_carlo_localization.cpp
  scan_to_map_matcher.cpp
  imu_integrator.cpp
  fastslam.cpp
  front_end.cpp
  fastslam_runner.cpp
)
target_include_directories(hslam_frontend PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hslam_frontend PUBLIC hslam_core hslam_mapping)
target_link_libraries(hslam_frontend PUBLIC Threads::Threads)
# The projection's per-point loop vectorises only when sqrt need not set errno (its argument
# is a sum of squares) and both sides of FastAtan2's selects may be evaluated; neither flag
# changes a computed value.
set_source_files_properties(polar_scan_matcher.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
