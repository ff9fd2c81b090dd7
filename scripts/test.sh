#!/usr/bin/env bash
# Installs what is missing, builds, and runs the test suite in three stages:
#   1. every test on the Release build (build/);
#   2. the tests again, built with AddressSanitizer + UndefinedBehaviorSanitizer in
#      build-sanitize/ (-O1 with line tables only: half the compile time of -O2 -g, and
#      the reports still name file and line), all but the accuracy runs on the shared logs;
#   3. every parser fuzzed for 20 s (fuzz/run_fuzzers.sh, build-fuzz/).
# Shared data is found through HSLAM_DATA_DIR (default ../shared/data); with CI=true a
# missing data file fails its test. HSLAM_SKIP_SANITIZERS=1 skips stage 2,
# HSLAM_SKIP_FUZZ=1 stage 3; HSLAM_FUZZ_SECONDS sets the time per fuzz target.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
ctest --test-dir build --output-on-failure --timeout 900 -j "$(nproc)"

if [[ "${HSLAM_SKIP_SANITIZERS:-0}" != 1 ]]; then
  # The accuracy runs on the shared logs (label "accuracy": every *AccuracyTest, compare's
  # Intel run; tests/CMakeLists.txt) take minutes under the sanitizers; stage 1 checks their
  # numbers and the simulated tests drive the same code. The logs are still read here by
  # SharedLogsTest, SharedLogsMetricTest and MapCommandTest.IntelOdometry*.
  generator=()
  if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
  if [[ ! -f build-sanitize/CMakeCache.txt ]]; then
    cmake -S . -B build-sanitize "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DHSLAM_SANITIZE=ON \
      -DHSLAM_BUILD_BENCHMARKS=OFF >/dev/null
  fi
  cmake --build build-sanitize --parallel "$(nproc)"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-sanitize --output-on-failure --timeout 1800 -j "$(nproc)" \
    -LE accuracy
fi

if [[ "${HSLAM_SKIP_FUZZ:-0}" != 1 ]]; then
  bash fuzz/run_fuzzers.sh "${HSLAM_FUZZ_SECONDS:-20}"
fi
