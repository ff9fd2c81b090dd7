#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite twice: the Release build
# (build/), then the same tests built with AddressSanitizer + UndefinedBehaviorSanitizer
# (build-sanitize/). Shared data is found through HSLAM_DATA_DIR (default ../shared/data);
# with CI=true a missing data file fails its test. HSLAM_SKIP_SANITIZERS=1 skips the
# second pass. Last, every parser is fuzzed for 45 s (fuzz/run_fuzzers.sh, build-fuzz/);
# HSLAM_SKIP_FUZZ=1 skips that.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
ctest --test-dir build --output-on-failure --timeout 900 -j "$(nproc)"

if [[ "${HSLAM_SKIP_SANITIZERS:-0}" != 1 ]]; then
  generator=()
  if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
  if [[ ! -f build-sanitize/CMakeCache.txt ]]; then
    cmake -S . -B build-sanitize "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DHSLAM_SANITIZE=ON -DHSLAM_BUILD_BENCHMARKS=OFF >/dev/null
  fi
  cmake --build build-sanitize --parallel "$(nproc)"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-sanitize --output-on-failure --timeout 1800 -j "$(nproc)"
fi

if [[ "${HSLAM_SKIP_FUZZ:-0}" != 1 ]]; then
  bash fuzz/run_fuzzers.sh 45
fi
