#!/usr/bin/env bash
# Whole-log benchmark: runs `hslam map` on each shared log with each method and prints
# wall time, ms per scan, real-time factor, peak RSS, loop closures accepted/rejected
# (hybrid) and the relation errors, so speed and accuracy are read together.
#   bench/whole_log_benchmark.sh [LOGS...]          (default: intel aces fr079)
#   METHODS="odometry psm frontend hybrid" MOTIONS="odometry laser" bench/whole_log_benchmark.sh intel
#   VARIANTS="weighted:energy per-particle:energy weighted:likelihood-field" sets the
#   filter's map modes and measurement models for frontend and hybrid (default: weighted:energy).
set -euo pipefail
cd "$(dirname "$0")/.."
data=${HSLAM_DATA_DIR:-../shared/data}/radish
hslam=build/bin/hslam
out=${OUT:-out/bench}
methods=${METHODS:-"odometry psm frontend hybrid"}
variants=${VARIANTS:-"weighted:energy"}
motions=${MOTIONS:-"odometry laser"}
logs=("$@")
mkdir -p "$out"
[[ ${#logs[@]} -gt 0 ]] || logs=(intel aces fr079)

json_number() {  # json_number FILE KEY: the first number after "KEY":
  grep -o "\"$2\": [-0-9.e+]*" "$1" | head -1 | sed 's/.*: //'
}

printf "%-6s %-14s %-9s %8s %9s %9s %8s %9s %11s | %-22s %-22s\n" log method motion "wall s" \
  "ms/scan" "max ms" "RTF" "RSS MiB" "loops a/r" "all: trans m / rot deg" "local: trans m / rot deg"
for log in "${logs[@]}"; do
  for method in $methods; do
    for motion in $motions; do
      [[ $method == odometry && $motion != odometry ]] && continue
      method_variants=(none)
      [[ $method == frontend || $method == hybrid ]] && read -r -a method_variants <<<"$variants"
      for variant in "${method_variants[@]}"; do
      name=$method
      extra=()
      if [[ $variant != none ]]; then
        extra=(--map-mode "${variant%%:*}" --measurement "${variant##*:}")
        name=$method:${variant%%:*}:${variant##*:}
        name=${name/weighted:energy/w:e}; name=${name/per-particle/pp}; name=${name/likelihood-field/lf}
        name=${name/weighted/w}; name=${name/energy/e}
      fi
      dir=$out/$log-${name//:/-}-$motion
      /usr/bin/time -f "%e %M" -o "$dir.time" "$hslam" map "$data/$log.clf.bz2" \
        --method "$method" --motion "$motion" --out "$dir" --quiet "${extra[@]}"
      read -r wall rss_kib <"$dir.time"
      report=$dir/report.json
      mean=$(grep -A1 '"ms_per_scan"' "$report" | tail -1 | sed 's/.*: //; s/,//')
      max=$(grep -A3 '"ms_per_scan"' "$report" | grep '"max"' | sed 's/.*: //; s/,//')
      rtf=$(json_number "$report" real_time_factor)
      loops=-
      if grep -q '"loop_closures"' "$report"; then
        loops="$(json_number "$report" accepted)/$(json_number "$report" rejected)"
      fi
      evaluation=$("$hslam" evaluate --trajectory "$dir/trajectory.tum" \
        --relations "$data/$log.relations")
      all=$(echo "$evaluation" | awk '/^all:/ {print $3 " / " $8}')
      local_=$(echo "$evaluation" | awk '/^local/ {print $6 " / " $11}')
      printf "%-6s %-14s %-9s %8.2f %9.3f %9.2f %8.0f %9.0f %11s | %-22s %-22s\n" "$log" \
        "$name" "$motion" "$wall" "$mean" "$max" "$rtf" "$((rss_kib / 1024))" "$loops" "$all" \
        "$local_"
      done
    done
  done
done
