add_library(hslam_core
  pose2.cpp
  sensor_data.cpp
  log_source.cpp
  message_reorderer.cpp
  line_reader.cpp
  carmen_reader.cpp
  carmen_writer.cpp
  trajectory_io.cpp
  g2o_io.cpp
  json_writer.cpp
  file_io.cpp
  odometry_interpolation.cpp
  resource_usage.cpp
  numeric_table_reader.cpp
  world.cpp
  image_codec.cpp
  builtin_worlds.cpp
  random_world.cpp
  simulator.cpp
)
target_include_directories(hslam_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hslam_core PUBLIC Eigen3::Eigen hslam_opencv
                      PRIVATE ZLIB::ZLIB BZip2::BZip2 ${CMAKE_DL_LIBS})
# Every program that links core may load the codecs module: build it with them.
add_dependencies(hslam_core hslam_image_codecs)
