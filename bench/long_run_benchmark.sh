#!/usr/bin/env bash
# Long-run benchmark (SPEC §5, issues 7 and 23): the simulated corridor-loop building
# driven LAPS times with the LASER (default 10 laps with the UTM-30LX: 69 852 scans of 1081
# beams, 58 min of data) and mapped by each method; prints peak RSS, ms per scan overall
# and over the first and last tenth of the run (a run that slows down over time shows a
# ratio above 1) and the ATE against the ground truth; then the peak RSS of `hslam info`.
# The log is streamed, so RSS grows with the building and the keyframes, not the scans.
#   bench/long_run_benchmark.sh     METHODS="psm frontend hybrid" LAPS=10 LASER=utm30lx
# (LAPS=5 LASER=lms200: the 17 469-scan run of the earlier tables.)
set -euo pipefail
cd "$(dirname "$0")/.."
hslam=build/bin/hslam
out=${OUT:-out/long-run}
laps=${LAPS:-10}
laser=${LASER:-utm30lx}
methods=${METHODS:-"psm frontend hybrid"}
mkdir -p "$out"
"$hslam" simulate --world corridor-loop --laps "$laps" --laser "$laser" --seed 1 \
  --out "$out/sim" >/dev/null

json_number() {  # json_number FILE KEY: the first number after "KEY":
  grep -o "\"$2\": [-0-9.e+]*" "$1" | head -1 | sed 's/.*: //'
}

printf "%-9s %7s %8s %9s %11s %10s %7s %8s %10s\n" method scans "wall s" "ms/scan" \
  "first 10%" "last 10%" ratio "RSS MiB" "ATE rmse m"
for method in $methods; do
  dir=$out/$method
  /usr/bin/time -f "%e %M" -o "$dir.time" "$hslam" map "$out/sim/log.clf" --method "$method" \
    --out "$dir" --quiet
  read -r wall rss_kib <"$dir.time"
  report=$dir/report.json
  scans=$(json_number "$report" scans_processed)
  mean=$(json_number "$report" mean)
  first=$(json_number "$report" first_tenth_mean)
  last=$(json_number "$report" last_tenth_mean)
  ate=$("$hslam" evaluate --trajectory "$dir/trajectory.tum" \
    --groundtruth "$out/sim/groundtruth.tum" | awk '/ATE position/ {print $4}')
  ratio=$(awk -v a="$last" -v b="$first" 'BEGIN { printf "%.2f", (b > 0 ? a / b : 0) }')
  printf "%-9s %7d %8.2f %9.3f %11.3f %10.3f %7s %8d %10s\n" "$method" "$scans" "$wall" \
    "$mean" "$first" "$last" "$ratio" "$((rss_kib / 1024))" "$ate"
done
/usr/bin/time -f "%M" -o "$out/info.time" "$hslam" info "$out/sim/log.clf" >/dev/null
echo "hslam info: $(($(cat "$out/info.time") / 1024)) MiB peak RSS"
