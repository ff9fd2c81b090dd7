#!/usr/bin/env python3
"""How a relations file's translations differ from a trajectory's, relation by relation.

    python3 scripts/relation_offsets.py RELATIONS TRAJECTORY.tum [--max-dt 5] [--baseline B.tum]

For every relation (t1, t2, x, y, ..., yaw) with t2 - t1 <= --max-dt whose two times are
poses of the trajectory (within 0.1 s), prints the histogram of |reference - trajectory|
in 5 mm bins, and how the differences split along / across the relation's direction.
Run on the raw-odometry trajectory (`hslam map LOG --method odometry`) it shows how the
reference was made: on ACES, the local relations are the odometry moved by 0, 5, 7.07
(5, 5) or 10 cm — a 5 cm lattice of corrections — which bounds what any method can
score there.
With --baseline (e.g. that odometry trajectory) it also prints how far TRAJECTORY follows
the reference's departures from the baseline: over the relations the reference moves by
2.5 cm or more, the mean of (trajectory - baseline) along (reference - baseline), and over
those it leaves at the baseline (< 2.5 mm), the mean |trajectory - baseline|.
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
    parser.add_argument('--baseline')
    args = parser.parse_args()
    times, poses = load_tum(args.trajectory)
    if not times:
        sys.exit(f'{args.trajectory}: no poses')
    base_times, base_poses = load_tum(args.baseline) if args.baseline else ([], [])
    if args.baseline and not base_times:
        sys.exit(f'{args.baseline}: no poses')
    followed = []  # (trajectory - baseline) along (reference - baseline), moved relations
    kept = []  # |trajectory - baseline| where the reference is the baseline
    moves = []  # |reference - baseline| of the moved relations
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
            if args.baseline:
                c, d = pose_at(base_times, base_poses, t1), pose_at(base_times, base_poses, t2)
                if c is None or d is None:
                    continue
                bx, by = relative(c, d)
                moved = math.hypot(x - bx, y - by)
                if moved >= 0.025:
                    followed.append(((ex - bx) * (x - bx) + (ey - by) * (y - by)) / moved)
                    moves.append(moved)
                elif moved < 0.0025:
                    kept.append(math.hypot(ex - bx, ey - by))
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
    if followed:
        print(f'{len(followed)} relations the reference moves >= 2.5 cm from the baseline: the '
              f'trajectory follows {sum(followed) / len(followed):.4f} m of its '
              f'{sum(moves) / len(moves):.4f} m on average')
    if kept:
        print(f'{len(kept)} relations the reference leaves at the baseline: the trajectory '
              f'differs from it by {sum(kept) / len(kept):.4f} m on average')


if __name__ == '__main__':
    main()
