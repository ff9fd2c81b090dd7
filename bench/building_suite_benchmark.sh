#!/usr/bin/env bash
# Building-suite benchmark: runs `hslam map` with the defaults on every run of
# ../shared/data/buildings (seven buildings × two odometry error levels) with each method
# and prints one table: ATE rmse and max against the ground truth, loop closures accepted /
# rejected, wall time and peak memory per run, then a mean and a worst-case line per method.
#   bench/building_suite_benchmark.sh [RUNS...]       (default: all 14, e.g. orebro-harsh)
#   METHODS="psm frontend hybrid" JOBS=2 bench/building_suite_benchmark.sh
#   EXTRA="--set backend.loop.drift_fraction=0.1" passes options to every `hslam map`.
# JOBS > 1 runs maps side by side (faster; the wall times then include the contention).
set -euo pipefail
cd "$(dirname "$0")/.."
data=${HSLAM_DATA_DIR:-../shared/data}/buildings
hslam=${HSLAM_BINARY:-build/bin/hslam}
out=${OUT:-out/suite}
methods=${METHODS:-"odometry psm frontend hybrid"}
jobs=${JOBS:-1}
read -r -a extra <<<"${EXTRA:-}"
runs=("$@")
if [[ ${#runs[@]} -eq 0 ]]; then
  for log in "$data"/*.clf.bz2; do runs+=("$(basename "$log" .clf.bz2)"); done
fi
[[ ${#runs[@]} -gt 0 ]] || { echo "no building logs in $data" >&2; exit 2; }
mkdir -p "$out"

run_one() {  # run_one RUN METHOD: map, evaluate, and write DIR/row.txt
  local run=$1 method=$2 dir=$out/$1-$2
  rm -rf "$dir"
  if ! /usr/bin/time -f "%e %M" -o "$dir.time" "$hslam" map "$data/$run.clf.bz2" \
    --method "$method" --out "$dir" --quiet "${extra[@]}" 2>"$dir.stderr"; then
    echo "$run $method FAILED" >"$dir.row"
    return
  fi
  local wall rss_kib ate
  read -r wall rss_kib <"$dir.time"
  ate=$("$hslam" evaluate --trajectory "$dir/trajectory.tum" \
    --groundtruth "$data/$run.groundtruth.tum" | awk '/^ATE position/ {print $4, $10}')
  local accepted=- rejected=-
  if grep -q '"loop_closures"' "$dir/report.json"; then
    accepted=$(grep -A1 '"loop_closures"' "$dir/report.json" | tail -1 | tr -dc '0-9')
    rejected=$(grep -A2 '"loop_closures"' "$dir/report.json" | tail -1 | tr -dc '0-9')
  fi
  echo "$run $method $ate $accepted $rejected $wall $((rss_kib / 1024))" >"$dir.row"
}

pids=()
for run in "${runs[@]}"; do
  for method in $methods; do
    run_one "$run" "$method" &
    pids+=($!)
    if ((${#pids[@]} >= jobs)); then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
  done
done
wait

printf "%-26s %-9s %9s %9s %11s %8s %8s\n" run method "ATE rmse" "ATE max" "loops a/r" \
  "wall s" "RSS MiB"
for method in $methods; do
  rows=$(for run in "${runs[@]}"; do cat "$out/$run-$method.row"; done)
  median=$(echo "$rows" | awk '$3 != "FAILED" {print $3}' | sort -g |
    awk '{v[NR] = $1} END {if (NR) print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}')
  echo "$rows" | awk -v method="$method" -v median="${median:-0}" '
    $3 == "FAILED" { printf "%-26s %-9s FAILED\n", $1, $2; failed++; next }
    {
      printf "%-26s %-9s %9.3f %9.3f %11s %8.2f %8d\n", $1, $2, $3, $4, $5 "/" $6, $7, $8
      n++; sum_rmse += $3; sum_max += $4; sum_wall += $7; sum_rss += $8
      if ($3 > worst_rmse) worst_rmse = $3
      if ($4 > worst_max) worst_max = $4
      if ($7 > worst_wall) worst_wall = $7
      if ($8 > worst_rss) worst_rss = $8
    }
    END {
      if (n == 0) exit
      printf "%-26s %-9s %9.3f %9.3f %11s %8.2f %8d\n", "mean (median " sprintf("%.3f", median) ")",
        method, sum_rmse / n, sum_max / n, "", sum_wall / n, sum_rss / n
      printf "%-26s %-9s %9.3f %9.3f %11s %8.2f %8d\n", "worst", method, worst_rmse, worst_max,
        "", worst_wall, worst_rss
      if (failed) printf "%d runs FAILED\n", failed
    }'
done
