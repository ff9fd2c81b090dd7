#!/usr/bin/env bash
# Builds the libFuzzer targets into build-fuzz/ (clang, ASan + UBSan, asserts on), makes
# the seed corpora (fuzz/make_corpus.sh) and runs each target for SECONDS (default 60),
# HSLAM_FUZZ_JOBS targets at a time (default: one per core).
# Prints per target the executions and whether anything was found; exits 1 on a finding
# and keeps the input under build-fuzz/findings/TARGET/ (reproduce: build-fuzz/bin/TARGET
# FILE). Inputs that reach new code accumulate in build-fuzz/fuzz-corpus/TARGET/.
# Installs only clang and libclang-rt-14-dev, when missing and run as root.
#   bash fuzz/run_fuzzers.sh [SECONDS_PER_TARGET]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
if [[ ! "$seconds" =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: fuzz/run_fuzzers.sh [SECONDS_PER_TARGET]" >&2
  exit 2
fi

packages=(clang libclang-rt-14-dev)
missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done
if ((${#missing[@]} > 0)); then
  if [[ $(id -u) -ne 0 ]]; then
    echo "run_fuzzers: missing ${missing[*]}: as root," \
      "apt-get install -y --no-install-recommends ${missing[*]}" >&2
    exit 1
  fi
  echo "run_fuzzers: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

build="build-fuzz"
targets=(carmen_reader_fuzzer g2o_io_fuzzer map_io_fuzzer config_fuzzer mcap_reader_fuzzer
  cdr_fuzzer)
generator=()
if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
if [[ ! -f $build/CMakeCache.txt ]]; then
  # -O1 without NDEBUG: debug-only checks stay on; line tables only (-g1) are enough for
  # reports that name file and line, and compile a third faster than -g.
  cmake -S . -B "$build" "${generator[@]}" -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
    -DHSLAM_FUZZ=ON -DHSLAM_BUILD_TESTS=OFF -DHSLAM_BUILD_BENCHMARKS=OFF >/dev/null
fi
cmake --build "$build" --target "${targets[@]}" --parallel "${HSLAM_BUILD_JOBS:-$(nproc)}"
bash fuzz/make_corpus.sh "$build/seeds"

# fuzz TARGET: runs one target for SECONDS; its output goes to fuzz-logs/TARGET.log, its
# exit code and duration to fuzz-logs/TARGET.status.
fuzz() {
  local target=$1 seeds
  case $target in
    carmen_reader_fuzzer) seeds=carmen ;;
    g2o_io_fuzzer) seeds=g2o ;;
    map_io_fuzzer) seeds=map ;;
    config_fuzzer) seeds=config ;;
    mcap_reader_fuzzer) seeds=mcap ;;
    cdr_fuzzer) seeds=cdr ;;
  esac
  local work=$build/fuzz-corpus/$target findings=$build/findings/$target
  local log=$build/fuzz-logs/$target.log start=$SECONDS rc=0
  mkdir -p "$work" "$findings" "$(dirname "$log")"
  "$build/bin/$target" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$findings/" "$work" "$build/seeds/$seeds" \
    >"$log" 2>&1 || rc=$?
  echo "$rc $((SECONDS - start))" >"$build/fuzz-logs/$target.status"
}

# Each target is one process on one core: up to HSLAM_FUZZ_JOBS (default: the number of
# cores) run at once, which halves the wall time on two cores and fuzzes each as long.
jobs_max=${HSLAM_FUZZ_JOBS:-$(nproc)}
rm -f "$build"/fuzz-logs/*.status
for target in "${targets[@]}"; do
  while (($(jobs -rp | wc -l) >= jobs_max)); do wait -n || true; done
  fuzz "$target" &
done
wait

found=0
for target in "${targets[@]}"; do
  log=$build/fuzz-logs/$target.log
  read -r rc elapsed <"$build/fuzz-logs/$target.status"
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  inputs=$(find "$build/fuzz-corpus/$target" -type f | wc -l)
  summary="$target: ${runs:-?} executions in $elapsed s, $inputs inputs"
  if ((rc == 0)); then
    echo "run_fuzzers: $summary, nothing found"
  else
    found=1
    artifact=$(sed -n 's/.*Test unit written to //p' "$log" | tail -n 1)
    echo "run_fuzzers: $summary, FOUND (exit $rc): ${artifact:-see $log}"
    grep -E "ERROR|SUMMARY|fuzz check failed|#[0-9]+ 0x" "$log" | head -n 30 || true
  fi
done
exit "$found"
