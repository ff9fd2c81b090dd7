#!/usr/bin/env bash
# The demo: installs what is missing, builds, simulates the built-in office world
# (30 m x 20 m, +10 % left-wheel encoder error, as in the PSM-FastSLAM paper's Fig. 2),
# maps it with raw odometry, with PSM laser odometry and with the FastSLAM front end,
# and scores each against the simulator's ground truth.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh >/dev/null
out=${1:-out/demo}
hslam=build/bin/hslam

"$hslam" simulate --world office --out "$out/sim" --seed 1
for method in odometry psm frontend; do
  "$hslam" map "$out/sim/log.clf" --method "$method" --out "$out/$method" --quiet
done
echo
for method in odometry psm frontend; do
  ate=$("$hslam" evaluate --trajectory "$out/$method/trajectory.tum" \
    --groundtruth "$out/sim/groundtruth.tum" | grep "ATE position")
  printf "%-9s %s\n" "$method" "$ate"
  echo "          map: $out/$method/map.png"
done
echo "world:    $out/sim/world.pgm (the simulator's ground truth)"
