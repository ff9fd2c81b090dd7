#!/usr/bin/env python3
"""A building-suite log with its ground truth as odometry (both FLASER pose fields).

    scripts/groundtruth_as_odometry.py ../shared/data/buildings/orebro-moderate.clf.bz2 OUT.clf

The ground truth is NAME.groundtruth.tum beside the log, one pose per FLASER line in order.
Mapping OUT.clf shows what the scans allow with perfect odometry (docs/tuning.md).
"""
import bz2
import math
import sys


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    log_path, out_path = sys.argv[1], sys.argv[2]
    truth_path = log_path[: -len(".clf.bz2")] + ".groundtruth.tum"
    with open(truth_path) as f:
        truth = [line.split() for line in f if line.strip() and not line.startswith("#")]
    index = 0
    with bz2.open(log_path, "rt") as log, open(out_path, "w") as out:
        for line in log:
            fields = line.split()
            if fields and fields[0] == "FLASER":
                if index >= len(truth):
                    sys.exit(f"{truth_path}: fewer poses than FLASER lines in {log_path}")
                beams = int(fields[1])
                _, x, y, _, _, _, qz, qw = truth[index][:8]
                index += 1
                yaw = f"{2 * math.atan2(float(qz), float(qw)):.6f}"
                fields[2 + beams : 2 + beams + 6] = [x, y, yaw, x, y, yaw]
                line = " ".join(fields) + "\n"
            out.write(line)


if __name__ == "__main__":
    main()
