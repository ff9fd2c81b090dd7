# libFuzzer targets, one per parser (configure with -DHSLAM_FUZZ=ON and clang; run them
# with fuzz/run_fuzzers.sh). The config loader has no target yet: add config_fuzzer here
# when it lands (SPEC §5: every parser fuzzed).
function(hslam_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

hslam_add_fuzzer(carmen_reader_fuzzer hslam_core)
hslam_add_fuzzer(g2o_io_fuzzer hslam_core)
hslam_add_fuzzer(map_io_fuzzer hslam_mapping)
