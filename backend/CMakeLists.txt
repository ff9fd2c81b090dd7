add_library(hslam_backend
  pose_graph_2d.cpp
  correlative_scan_matcher.cpp
  loop_closure.cpp
  local_scan_matcher.cpp
  motion_evidence.cpp
  point_line_icp.cpp
  scan_walls.cpp
  drift_loop_search.cpp
  back_end.cpp
  hybrid_slam.cpp
  scan_alignment.cpp
  internal/linear_initial_guess.cpp
  internal/match_ridge.cpp
)
target_include_directories(hslam_backend PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hslam_backend PUBLIC hslam_core hslam_mapping hslam_frontend Ceres::ceres)
# libgomp for omp_set_max_active_levels around Ceres' solve (pose_graph_2d.cpp), linked
# without -fopenmp so that no backend code (Eigen included) starts parallel regions itself.
if(OpenMP_CXX_FOUND)
  target_link_libraries(hslam_backend PRIVATE ${OpenMP_CXX_LIBRARIES})
  target_include_directories(hslam_backend PRIVATE ${OpenMP_CXX_INCLUDE_DIRS})
  target_compile_definitions(hslam_backend PRIVATE HSLAM_HAVE_OPENMP)
endif()
