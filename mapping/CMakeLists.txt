add_library(hslam_mapping
  occupancy_grid.cpp
  likelihood_field.cpp
  local_distance_map.cpp
  ray_casting.cpp
  map_io.cpp
  map_image.cpp
  trajectory_map_builder.cpp
)
target_include_directories(hslam_mapping PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hslam_mapping PUBLIC hslam_core hslam_opencv PRIVATE ${HSLAM_YAML_TARGET})
