#!/usr/bin/env bash
# The README's result blocks, computed by the build so that they cannot go stale: the
# demo's printout, the benchmark logs' accuracy table and the across-CPUs table. Runs the
# demo and `hslam map` on the three benchmark logs (default settings, seed 1) twice: as
# this CPU runs them, and on glibc's baseline libm (GLIBC_TUNABLES, no FMA variants); then
# writes each block between "<!-- readme_numbers NAME -->" and "<!-- /readme_numbers -->".
#   scripts/readme_numbers.sh           rewrite the blocks of README.md
#   scripts/readme_numbers.sh --check   exit 1 with a diff when a block is stale (a test)
# HSLAM_BINARY (default build/bin/hslam), HSLAM_DATA_DIR (default ../shared/data). CI runs
# the check as the ctest test ReadmeNumbers.
# The blocks hold the numbers of a CPU with FMA and AVX2 (the machine the README names);
# on a CPU without them only the baseline column is computed, and the rest is kept.
set -euo pipefail
cd "$(dirname "$0")/.."
check=0
if [[ "${1:-}" == "--check" ]]; then check=1; fi
hslam=$(realpath "${HSLAM_BINARY:-build/bin/hslam}")
data=${HSLAM_DATA_DIR:-../shared/data}
radish=$data/radish
readme=README.md
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
baseline_env=(env GLIBC_TUNABLES=glibc.cpu.hwcaps=-FMA,-AVX2,-FMA4)
fma=0
if grep -qw fma /proc/cpuinfo && grep -qw avx2 /proc/cpuinfo; then fma=1; fi
logs=(intel aces fr079)
# Without the shared data: skipped (77, as ctest's SKIP_RETURN_CODE), a failure under CI.
for log in "${logs[@]}"; do
  if [[ ! -f $radish/$log.clf.bz2 ]]; then
    echo "readme_numbers: missing $radish/$log.clf.bz2" >&2
    if [[ "${CI:-}" == true ]]; then exit 2; fi
    exit 77
  fi
done

# run_all VARIANT [env...]: the demo and the three logs, into $work/VARIANT.
run_all() {
  local variant=$1
  shift
  local dir=$work/$variant
  mkdir -p "$dir"
  HSLAM_BINARY=$hslam "$@" scripts/demo.sh "$dir/demo" >"$dir/demo.txt"
  for log in "${logs[@]}"; do
    "$@" "$hslam" map "$radish/$log.clf.bz2" --out "$dir/$log" --quiet
    "$@" "$hslam" evaluate --trajectory "$dir/$log/trajectory.tum" \
      --relations "$radish/$log.relations" >"$dir/$log.txt"
  done
}
run_all baseline "${baseline_env[@]}" &
baseline_pid=$!
if ((fma)); then run_all native env; fi
wait "$baseline_pid"

# accuracy VARIANT LOG: "trans / rot" over all relations; local_accuracy: within 5 s.
accuracy() { awk '/^all:/ { print $3 " / " $8 }' "$work/$1/$2.txt"; }
local_accuracy() { awk '/^local/ { print $6 " / " $11 }' "$work/$1/$2.txt"; }
json_number() { sed -n "s/.*\"$2\": \([0-9.]*\).*/\1/p" "$1" | head -n 1; }
# demo_ate VARIANT METHOD: the demo's ATE rmse of the method.
demo_ate() { awk -v m="$2" '$1 == m && $2 == "ATE" { print $5 }' "$work/$1/demo.txt"; }
# block NAME: the README's current block.
block() { awk -v name="$1" '$0 == "<!-- readme_numbers " name " -->" { on = 1; next }
  on && $0 == "<!-- /readme_numbers -->" { exit } on { print }' "$readme"; }

declare -A fresh
if ((fma)); then
  fresh[demo]=$(sed -n '/ATE position/p; /keyframes, loop closures/p' "$work/native/demo.txt" |
    sed 's/^/    /')
  rows="| log | all: trans m / rot deg | local (≤ 5 s) | Cartographer (published) | target | loops accepted / rejected |
|---|---|---|---|---|---|"
  declare -A cartographer=([intel]="0.0229 / 0.453" [aces]="0.0375 / 0.373" [fr079]="0.0452 / 0.538")
  declare -A target=([intel]="0.020 / 0.40" [aces]="0.0375 / 0.35" [fr079]="0.035 / 0.45")
  for log in "${logs[@]}"; do
    all=$(accuracy native "$log")
    met=$(awk -v a="$all" -v t="${target[$log]}" 'BEGIN { split(a, x, " / "); split(t, y, " / ");
      print (x[1] <= y[1] && x[2] <= y[2]) ? "✓" : "✗" }')
    report=$work/native/$log/report.json
    rows+="
| $log | **$all** | $(local_accuracy native "$log") | ${cartographer[$log]} | ≤ ${target[$log]} $met | $(json_number "$report" accepted) / $(json_number "$report" rejected) |"
  done
  fresh[benchmark-logs]=$rows
fi

# The across-CPUs table: with FMA (this CPU's run, or the README's cell on a CPU without
# FMA, which cannot compute it) and without.
current_fma() { block across-cpus | awk -F' \\| ' -v run="$1" '$1 == "| " run { print $2 }'; }
rows="| run | with FMA (the tables) | without FMA |
|---|---|---|"
for log in "${logs[@]}" demo-frontend demo-hybrid; do
  case $log in
    demo-*) method=${log#demo-}; run="demo $method"
      without=$(demo_ate baseline "$method")
      if ((fma)); then with=$(demo_ate native "$method"); else with=$(current_fma "$run"); fi ;;
    *) run="$log hybrid"
      without=$(accuracy baseline "$log")
      if ((fma)); then with=$(accuracy native "$log"); else with=$(current_fma "$run"); fi ;;
  esac
  rows+="
| $run | $with | $without |"
done
fresh[across-cpus]=$rows

status=0
for name in demo benchmark-logs across-cpus; do
  if [[ -z "${fresh[$name]+set}" ]]; then
    echo "readme_numbers: $name not computed here (this CPU lacks FMA or AVX2)"
    continue
  fi
  if ! grep -qx "<!-- readme_numbers $name -->" "$readme"; then
    echo "readme_numbers: README.md has no block '$name'" >&2
    exit 2
  fi
  if ((check)); then
    if ! diff <(block "$name") <(printf '%s\n' "${fresh[$name]}") >"$work/$name.diff"; then
      echo "readme_numbers: README.md block '$name' is stale (< README, > this build):"
      cat "$work/$name.diff"
      status=1
    else
      echo "readme_numbers: $name up to date"
    fi
  else
    printf '%s\n' "${fresh[$name]}" >"$work/$name.new"
    awk -v name="$name" -v file="$work/$name.new" '
      $0 == "<!-- readme_numbers " name " -->" { print; while ((getline line < file) > 0) print line; skip = 1; next }
      skip && $0 == "<!-- /readme_numbers -->" { skip = 0 }
      !skip { print }' "$readme" >"$work/README.md"
    cp "$work/README.md" "$readme"
    echo "readme_numbers: wrote $name"
  fi
done
exit "$status"
