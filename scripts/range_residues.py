#!/usr/bin/env python3
"""How finely a CARMEN log's laser resolves range: the centimetre residues mod 5 cm.

    python3 scripts/range_residues.py LOG [--scans N]

Reads the FLASER lines (plain, .gz or .bz2) and counts every range below 40 m by its whole
centimetres mod 5. A laser that resolves 1 cm spreads them evenly (20 % each: intel, fr079);
in 71 % of ACES' scans at least 90 % of the ranges fall on two residues, which change from
scan to scan (over the log: 1 cm 52 %, 4 cm 26 %, 0 and 3 cm 7 %): its ranges come in
5 cm steps, so a scan places a wall along its beams only to within a few centimetres.
"""
import argparse
import bz2
import collections
import gzip
import sys


def open_log(path):
    if path.endswith('.bz2'):
        return bz2.open(path, 'rt')
    if path.endswith('.gz'):
        return gzip.open(path, 'rt')
    return open(path)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('log')
    parser.add_argument('--scans', type=int, default=0, help='read only the first N scans')
    args = parser.parse_args()
    total = collections.Counter()
    scans = concentrated = 0
    with open_log(args.log) as f:
        for number, line in enumerate(f, 1):
            if not line.startswith('FLASER'):
                continue
            v = line.split()
            try:
                count = int(v[1])
                ranges = [float(r) for r in v[2:2 + count]]
            except (IndexError, ValueError):
                sys.exit(f'{args.log}:{number}: not a FLASER line')
            residues = collections.Counter(round(r * 100) % 5 for r in ranges if r < 40.0)
            hits = sum(residues.values())
            if hits == 0:
                continue
            total.update(residues)
            scans += 1
            top_two = sum(c for _, c in residues.most_common(2))
            concentrated += top_two >= 0.9 * hits
            if args.scans and scans >= args.scans:
                break
    if scans == 0:
        sys.exit(f'{args.log}: no FLASER scan with a hit')
    ranges = sum(total.values())
    shares = '  '.join(f'{k} cm: {total[k] / ranges:5.1%}' for k in range(5))
    print(f'{scans} scans, {ranges} ranges; residue mod 5 cm  {shares}')
    print(f'scans with >= 90 % of their ranges on two residues: {concentrated / scans:.1%}')


if __name__ == '__main__':
    main()
