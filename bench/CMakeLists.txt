# Benchmarks are added per component (Google Benchmark; binaries land in build/bin).

add_executable(mapping_benchmark mapping_benchmark.cpp)
target_link_libraries(mapping_benchmark PRIVATE hslam_mapping benchmark::benchmark)

add_executable(psm_benchmark psm_benchmark.cpp)
target_link_libraries(psm_benchmark PRIVATE hslam_frontend benchmark::benchmark)

add_executable(fastslam_benchmark fastslam_benchmark.cpp)
target_link_libraries(fastslam_benchmark PRIVATE hslam_frontend benchmark::benchmark)

add_executable(pose_graph_benchmark pose_graph_benchmark.cpp)
target_link_libraries(pose_graph_benchmark PRIVATE hslam_backend benchmark::benchmark)

add_executable(correlative_scan_matcher_benchmark correlative_scan_matcher_benchmark.cpp)
target_link_libraries(correlative_scan_matcher_benchmark PRIVATE hslam_backend benchmark::benchmark)

add_executable(bag_decode_benchmark bag_decode_benchmark.cpp)
target_link_libraries(bag_decode_benchmark PRIVATE hslam_bag PkgConfig::ZSTD benchmark::benchmark)
