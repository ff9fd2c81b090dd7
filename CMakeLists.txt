cmake_minimum_required(VERSION 3.22)
project(HybridSLAM VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(HSLAM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HSLAM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

option(HSLAM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Werror)
if(HSLAM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# libFuzzer targets (fuzz/, run by fuzz/run_fuzzers.sh): every library instrumented for
# coverage and checked by ASan + UBSan; clang only.
option(HSLAM_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(HSLAM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HSLAM_FUZZ=ON needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                        "configure a fresh build directory with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)
find_package(BZip2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
find_package(Ceres REQUIRED)
# Optional: only to keep CHOLMOD's OpenMP loops serial (backend/pose_graph_2d.cpp). GCC's
# libgomp is always there; a clang build finds libomp only when libomp-dev is installed.
find_package(OpenMP)

# Debian splits OpenCV and ships OpenCVConfig.cmake only with the full libopencv-dev
# metapackage, so the three split packages are found by hand (SPEC §6).
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs)
  find_library(OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
endforeach()
# imgcodecs is not linked into the libraries: it pulls in GDAL and some hundred libraries
# (52 MB resident before main), so it sits in a module loaded on first use
# (image_codecs/, core/image_codec.h). Its headers (the flag constants) are used.
add_library(hslam_opencv INTERFACE)
target_include_directories(hslam_opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
target_link_libraries(hslam_opencv INTERFACE ${OPENCV_imgproc_LIBRARY} ${OPENCV_core_LIBRARY})

# yaml-cpp 0.7's exported target name differs between packagings.
if(TARGET yaml-cpp::yaml-cpp)
  set(HSLAM_YAML_TARGET yaml-cpp::yaml-cpp)
else()
  set(HSLAM_YAML_TARGET yaml-cpp)
endif()

add_subdirectory(image_codecs)
add_subdirectory(core)
add_subdirectory(bag)
add_subdirectory(mapping)
add_subdirectory(frontend)
add_subdirectory(backend)
add_subdirectory(evaluation)
add_subdirectory(apps)

if(HSLAM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(HSLAM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(HSLAM_FUZZ)
  add_subdirectory(fuzz)
endif()
