#!/usr/bin/env python3
"""How a relations file's translations differ from a trajectory's, relation by relation.

    python3 scripts/relation_offsets.py RELATIONS TRAJECTORY.tum [--max-dt 5]

For every relation (t1, t2, x, y, ..., yaw) with t2 - t1 <= --max-dt whose two times are
poses of the trajectory (within 0.1 s), prints the histogram of |reference - trajectory|
in 5 mm bins, and how the differences split along / across the relation's direction.
Run on the raw-odometry trajectory (`hslam map LOG --method odometry`) it shows how the
reference was made: on ACES, the local relations are the odometry moved by 0, 5, 7.07
(5, 5) or 10 cm — a 5 cm lattice of corrections — which bounds what any method can
score there.
"""
import argparse
import bisect
import collections
import math
import sys


def load_tum(path):
    times, poses = [], []
    with open(path) as f:
        for line in f:
            if line.startswith('#') or not line.strip():
                continue
            v = line.split()
            times.append(float(v[0]))
            poses.append((float(v[1]), float(v[2]), 2.0 * math.atan2(float(v[6]), float(v[7]))))
    return times, poses


def pose_at(times, poses, t):
    i = bisect.bisect_left(times, t)
    best = min((j for j in (i - 1, i) if 0 <= j < len(times)), key=lambda j: abs(times[j] - t))
    return poses[best] if abs(times[best] - t) <= 0.1 else None


def relative(a, b):
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return c * dx + s * dy, -s * dx + c * dy


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('relations')
    parser.add_argument('trajectory')
    parser.add_argument('--max-dt', type=float, default=5.0)
    args = parser.parse_args()
    times, poses = load_tum(args.trajectory)
    if not times:
        sys.exit(f'{args.trajectory}: no poses')
    bins = collections.Counter()
    along = across = 0.0
    used = 0
    with open(args.relations) as f:
        for number, line in enumerate(f, 1):
            v = line.split()
            if not v or line.startswith('#'):
                continue
            if len(v) < 8:
                sys.exit(f'{args.relations}:{number}: expected 8 fields, found {len(v)}')
            t1, t2, x, y = float(v[0]), float(v[1]), float(v[2]), float(v[3])
            if t2 - t1 > args.max_dt:
                continue
            a, b = pose_at(times, poses, t1), pose_at(times, poses, t2)
            if a is None or b is None:
                continue
            ex, ey = relative(a, b)
            dx, dy = x - ex, y - ey
            bins[round(math.hypot(dx, dy) / 0.005)] += 1
            length = math.hypot(x, y)
            if length > 1e-3:
                along += abs((dx * x + dy * y) / length)
                across += abs((-dx * y + dy * x) / length)
            used += 1
    if used == 0:
        sys.exit('no relation matched the trajectory')
    print(f'{used} relations with t2 - t1 <= {args.max_dt:g} s')
    print('|reference - trajectory| (m)   relations   share')
    for k in sorted(bins):
        print(f'  {k * 0.005:.3f}                     {bins[k]:6d}   {bins[k] / used:6.1%}')
    print(f'mean |difference| along the relation {along / used:.4f} m, across {across / used:.4f} m')


if __name__ == '__main__':
    main()
