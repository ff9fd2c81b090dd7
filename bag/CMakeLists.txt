# ROS bags in: format detection, MCAP records, CDR, the ROS 2 messages HybridSLAM uses.
# A library of its own so that core needs neither the bag formats nor their compression
# libraries (liblz4, libzstd).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET GLOBAL liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)

add_library(hslam_bag
  log_format.cpp
  bag_reader_options.cpp
  cdr_reader.cpp
  ros_messages.cpp
  ros_conversions.cpp
  chunk_decompressor.cpp
  mcap_reader.cpp
  transform_tree.cpp
  bag_contents.cpp
  bag_reader.cpp
  bag_log_stream.cpp
)
target_include_directories(hslam_bag PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hslam_bag PUBLIC hslam_core PRIVATE PkgConfig::LZ4 PkgConfig::ZSTD)
