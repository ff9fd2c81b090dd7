include(GoogleTest)

# Test-only helpers: where the shared data lives, temporary folders.
add_library(hslam_testing testing/test_support.cpp)
target_include_directories(hslam_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hslam_testing PUBLIC hslam_core GTest::gtest)
target_compile_definitions(hslam_testing PRIVATE
  HSLAM_DEFAULT_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  HSLAM_BINARY_PATH="${CMAKE_BINARY_DIR}/bin/hslam")

# One executable per source folder; each test file mirrors a source file.
function(hslam_add_test_suite name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE hslam_testing GTest::gtest_main hslam_apps)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(core)
add_subdirectory(bag)
add_subdirectory(mapping)
add_subdirectory(frontend)
add_subdirectory(backend)
add_subdirectory(evaluation)
add_subdirectory(apps)
add_subdirectory(e2e)
