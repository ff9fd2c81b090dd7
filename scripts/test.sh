#!/usr/bin/env bash
# Builds everything and runs the whole test suite (ctest). Shared data is found through
# HSLAM_DATA_DIR (default ../shared/data); with CI=true a missing data file fails its test.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
ctest --test-dir build --output-on-failure --timeout 900 -j "$(nproc)"
