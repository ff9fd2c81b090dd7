include(GoogleTest)

# Test-only helpers: where the shared data lives, temporary folders.
add_library(hslam_testing testing/test_support.cpp testing/log_messages.cpp)
target_include_directories(hslam_testing PUBLIC ${PROJECT_SOURCE_DIR})
# The tests that check image files decode them with OpenCV directly.
target_link_libraries(hslam_testing PUBLIC hslam_core GTest::gtest ${OPENCV_imgcodecs_LIBRARY})
target_compile_definitions(hslam_testing PRIVATE
  HSLAM_DEFAULT_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  HSLAM_BINARY_PATH="${CMAKE_BINARY_DIR}/bin/hslam")

# One executable per source folder; each test file mirrors a source file. The tests
# matching HSLAM_ACCURACY_TESTS (a gtest filter) get the label "accuracy": the runs on the
# shared logs, which scripts/test.sh leaves out under the sanitizers (ctest -LE accuracy).
set(HSLAM_ACCURACY_TESTS "*AccuracyTest.*:CompareCommandTest.IntelRelationErrors*")
function(hslam_add_test_suite name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE hslam_testing GTest::gtest_main hslam_apps)
  gtest_discover_tests(${name} TEST_FILTER "-${HSLAM_ACCURACY_TESTS}" DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600)
  gtest_discover_tests(${name} TEST_FILTER "${HSLAM_ACCURACY_TESTS}" DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600 LABELS accuracy)
endfunction()

add_subdirectory(core)
add_subdirectory(bag)
add_subdirectory(mapping)
add_subdirectory(frontend)
add_subdirectory(backend)
add_subdirectory(evaluation)
add_subdirectory(apps)
add_subdirectory(e2e)

# The README's result blocks (demo, benchmark logs, building suite, across CPUs) against
# this build: scripts/readme_numbers.sh --check, about 3 minutes, so started first (COST).
# Not under the sanitizers (the numbers are the Release build's); skipped (77) without the
# shared data, except under CI.
if(NOT HSLAM_SANITIZE)
  add_test(NAME ReadmeNumbers COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/readme_numbers.sh --check)
  set_tests_properties(ReadmeNumbers PROPERTIES
    ENVIRONMENT "HSLAM_BINARY=$<TARGET_FILE:hslam>"
    SKIP_RETURN_CODE 77
    COST 10000
    TIMEOUT 1200)
endif()
