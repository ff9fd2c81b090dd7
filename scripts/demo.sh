#!/usr/bin/env bash
# The demo, the PSM-FastSLAM paper's Fig. 2 in one command: installs what is missing,
# builds, simulates the built-in office world (30 m x 20 m, +10 % left-wheel encoder
# error), maps it with raw odometry, the FastSLAM front end alone and the hybrid method
# (front end + pose-graph back end with loop closures), and scores each against the
# simulator's ground truth.
#   scripts/demo.sh [OUT]        outputs in OUT (default out/demo)
# HSLAM_BINARY=PATH uses that hslam binary and skips the install and the build.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/demo}
hslam=${HSLAM_BINARY:-build/bin/hslam}
if [[ -z "${HSLAM_BINARY:-}" ]]; then scripts/setup.sh >/dev/null; fi

"$hslam" simulate --world office --out "$out/sim" --seed 1
methods=(odometry frontend hybrid)
for method in "${methods[@]}"; do
  "$hslam" map "$out/sim/log.clf" --method "$method" --out "$out/$method" --quiet
done

# A number or an object's member from report.json: json_number FILE KEY.
json_number() { sed -n "s/.*\"$2\": \([0-9.]*\).*/\1/p" "$1" | head -n 1; }

echo
for method in "${methods[@]}"; do
  run=$out/$method
  ate=$("$hslam" evaluate --trajectory "$run/trajectory.tum" \
    --groundtruth "$out/sim/groundtruth.tum" | grep "ATE position")
  printf "%-9s %s\n" "$method" "$ate"
  keyframes=$(json_number "$run/report.json" keyframes)
  if [[ "$keyframes" != 0 ]]; then
    printf "          %s keyframes, loop closures: %s accepted, %s rejected\n" "$keyframes" \
      "$(json_number "$run/report.json" accepted)" "$(json_number "$run/report.json" rejected)"
  fi
  echo "          map:    $run/map.png"
  echo "          report: $run/report.html"
done
echo "world:    $out/sim/world.pgm (the simulator's ground truth)"
