#!/usr/bin/env bash
# The CARMEN -> MCAP round trip on the shared logs (issue 22): converts each log with the
# independent writers (tests/fixtures/bag/carmen_to_mcap.js, npm packages installed there
# with `npm ci` when missing), maps the log and its MCAP copy with each method and prints
# whether the trajectories are identical, else the largest position difference. Outputs
# go to OUT (default /tmp/hslam-bag-round-trip), never into the repository.
#   scripts/bag_round_trip.sh [OUT]     (LOGS="intel aces fr079", METHODS="odometry psm frontend hybrid")
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/hslam-bag-round-trip}
data_dir=${HSLAM_DATA_DIR:-../shared/data}
hslam=${HSLAM_BINARY:-build/bin/hslam}
mkdir -p "$out"
if [[ ! -d tests/fixtures/bag/node_modules ]]; then (cd tests/fixtures/bag && npm ci --silent); fi
for log in ${LOGS:-intel aces fr079}; do
  node tests/fixtures/bag/carmen_to_mcap.js "$data_dir/radish/$log.clf.bz2" "$out/$log.mcap" >/dev/null
  for method in ${METHODS:-odometry psm frontend hybrid}; do
    "$hslam" map "$data_dir/radish/$log.clf.bz2" --method "$method" --quiet --out "$out/$log-clf-$method"
    "$hslam" map "$out/$log.mcap" --method "$method" --quiet --out "$out/$log-mcap-$method"
    a=$out/$log-clf-$method/trajectory.tum b=$out/$log-mcap-$method/trajectory.tum
    if cmp -s "$a" "$b"; then
      echo "$log $method: identical ($(($(wc -l <"$a") - 1)) poses)"
    else
      python3 - "$a" "$b" "$log" "$method" <<'PY'
import math, sys
rows = [[list(map(float, l.split())) for l in open(p) if l.strip() and l[0] != "#"] for p in sys.argv[1:3]]
diff = max(math.hypot(a[1] - b[1], a[2] - b[2]) for a, b in zip(*rows))
print(f"{sys.argv[3]} {sys.argv[4]}: differ, {len(rows[0])} / {len(rows[1])} poses, largest position difference {diff:.3g} m")
PY
    fi
  done
done
