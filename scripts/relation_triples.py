#!/usr/bin/env python3
"""How consistent a relations file is with itself.

    python3 scripts/relation_triples.py RELATIONS [TRAJECTORY.tum]

Finds every triple of relations (t1, t2), (t2, t3), (t1, t3) and prints how far the
composition of the first two lands from the third (translation, metres). One trajectory
gives relations that compose exactly, so on a triple a trajectory whose headings match the
reference's cannot score a mean translational error below a third of that miss (heading
errors move the bound by about the heading error times the second relation's length). With a trajectory it also prints that
trajectory's mean error on the same relations. On ACES the 28 triples miss by 0.057 m on
average (intel 0.021 over 327, fr079 0.028 over 176): its relations carry errors of their
own of a few centimetres.
"""
import bisect
import math
import statistics
import sys

from relation_offsets import load_tum


def compose(a, b):
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])


def load_relations(path):
    relations = {}
    with open(path) as f:
        for line in f:
            v = line.split()
            if len(v) < 8 or line.startswith('#'):
                continue
            key = (round(float(v[0]), 3), round(float(v[1]), 3))
            relations[key] = (float(v[2]), float(v[3]), float(v[7]))
    return relations


def relative(times, poses, t1, t2):
    """The trajectory's motion from t1 to t2 in the frame at t1 (nearest poses)."""
    def at(t):
        i = bisect.bisect_left(times, t - 1e-3)
        return poses[min(i, len(poses) - 1)]
    a, b = at(t1), at(t2)
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return (c * dx + s * dy, -s * dx + c * dy)


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__.strip().split('\n')[2].strip())
    relations = load_relations(sys.argv[1])
    starting = {}
    for t1, t2 in relations:
        starting.setdefault(t1, []).append(t2)
    misses, used = [], []
    for (t1, t3), direct in relations.items():
        for t2 in starting.get(t1, []):
            if t2 >= t3 or (t2, t3) not in relations:
                continue
            composed = compose(relations[(t1, t2)], relations[(t2, t3)])
            misses.append(math.hypot(composed[0] - direct[0], composed[1] - direct[1]))
            used += [(t1, t2), (t2, t3), (t1, t3)]
    if not misses:
        print('no triples')
        return
    print('%d triples: composition misses the third by %.4f m mean, %.4f median, %.4f max'
          % (len(misses), statistics.mean(misses), statistics.median(misses), max(misses)))
    print('with the reference headings no trajectory scores below %.4f m mean on them'
          % (statistics.mean(misses) / 3.0))
    if len(sys.argv) == 3:
        times, poses = load_tum(sys.argv[2])
        errors = []
        for key in used:
            e = relative(times, poses, *key)
            r = relations[key]
            errors.append(math.hypot(e[0] - r[0], e[1] - r[1]))
        print('the trajectory: %.4f m mean on those relations' % statistics.mean(errors))


if __name__ == '__main__':
    main()
