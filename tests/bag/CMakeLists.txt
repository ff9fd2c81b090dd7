hslam_add_test_suite(bag_tests
  log_format_test.cpp
  cdr_reader_test.cpp
  ros_conversions_test.cpp
  transform_tree_test.cpp
  chunk_decompressor_test.cpp
  mcap_reader_test.cpp
  bag_reader_test.cpp
  bag_log_stream_test.cpp
  bag_round_trip_test.cpp
)
# The decompression tests compress with the libraries themselves.
target_link_libraries(bag_tests PRIVATE hslam_bag PkgConfig::LZ4 PkgConfig::ZSTD)
# The MCAP fixtures written by tests/fixtures/bag/generate.js (committed).
target_compile_definitions(bag_tests PRIVATE
  HSLAM_BAG_FIXTURE_DIR="${PROJECT_SOURCE_DIR}/tests/fixtures/bag")
# The round trip and the bad-input cases run the hslam binary.
add_dependencies(bag_tests hslam)
