#!/usr/bin/env bash
# The demo: simulate the built-in office world (30 m x 20 m, +10 % left-wheel error),
# map it, and score the result against the simulator's ground truth.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/demo}
hslam=build/bin/hslam

"$hslam" simulate --world office --out "$out/sim" --seed 1
"$hslam" map "$out/sim/log.clf" --method odometry --out "$out/odometry" --quiet
echo
echo "odometry only (+10 % left-wheel error) against the ground truth:"
"$hslam" evaluate --trajectory "$out/odometry/trajectory.tum" --groundtruth "$out/sim/groundtruth.tum"
echo
echo "map:        $out/odometry/map.png (the trajectory drawn on the map)"
echo "world:      $out/sim/world.pgm (the simulator's ground-truth world)"
