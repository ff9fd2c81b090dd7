# libFuzzer targets, one per parser (SPEC §5: every parser fuzzed). Configure with
# -DHSLAM_FUZZ=ON and clang; run them with fuzz/run_fuzzers.sh.
function(hslam_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

hslam_add_fuzzer(carmen_reader_fuzzer hslam_core)
hslam_add_fuzzer(g2o_io_fuzzer hslam_core)
hslam_add_fuzzer(map_io_fuzzer hslam_mapping)
hslam_add_fuzzer(mcap_reader_fuzzer hslam_bag)
hslam_add_fuzzer(cdr_fuzzer hslam_bag)

# The configuration loader is compiled in alone rather than linking hslam_apps, so the fuzz
# build compiles none of the commands; it needs the option structs of every component.
hslam_add_fuzzer(config_fuzzer hslam_backend ${HSLAM_YAML_TARGET})
target_sources(config_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/apps/config.cpp)
