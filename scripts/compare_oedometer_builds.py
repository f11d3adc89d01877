#!/usr/bin/env python3
"""Oedometer runs of two builds, several seeds each (issue 26, experiment level): are the mean
compression curve e(lg sigma_z) and the mean broken-bond curve of build A within the seed-to-seed
spread of the runs?

Usage: python3 scripts/compare_oedometer_builds.py --a DIR [DIR ...] --b DIR [DIR ...]
(each DIR an oedometer results folder with records.csv). For each run the state at the end of
every load step is taken, the curves are made monotone in sigma_z (running maximum) and
interpolated on a grid of lg sigma_z common to all runs; at each grid point the difference of
the two builds' means is compared with the seed-to-seed standard deviation (pooled over both
builds). Prints the largest ratio |mean_A - mean_B| / sd_seeds for e and for the broken ratio,
a table at a few stresses, and a permutation test of that largest ratio: every split of the runs
into two groups of the same sizes gives its own largest ratio, and p is the fraction of splits
whose largest ratio is at least the builds' (exact for the runs at hand, and it accounts for the
ratio being the largest of many correlated stresses). Standard library only."""
import itertools
import csv
import math
import sys


def load(d):
    rows = list(csv.DictReader(open(d + '/records.csv')))
    last = {}
    for r in rows:
        last[int(r['load_step [-]'])] = r
    pts = []
    smax = 0.0
    for k in sorted(last):
        r = last[k]
        s = float(r['sigma_z [Pa]'])
        if s <= smax or s <= 0:
            continue  # keep sigma_z increasing (the curve is read as a function of the stress)
        smax = s
        pts.append((math.log10(s), float(r['void_ratio [-]']),
                    float(r['broken_ratio_tension [-]']) + float(r['broken_ratio_shear [-]'])))
    return pts


def interp(pts, x, col):
    x = min(max(x, pts[0][0]), pts[-1][0])  # the grid's ends, up to rounding
    for (x0, *a), (x1, *b) in zip(pts, pts[1:]):
        if x0 <= x <= x1:
            t = (x - x0) / (x1 - x0) if x1 > x0 else 0.0
            return a[col] + t * (b[col] - a[col])
    return None


def mean_sd(v):
    m = sum(v) / len(v)
    return m, (math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0.0)


def main(argv):
    if '--a' not in argv or '--b' not in argv:
        sys.exit(__doc__)
    ia, ib = argv.index('--a'), argv.index('--b')
    A = argv[ia + 1:ib] if ia < ib else argv[ia + 1:]
    B = argv[ib + 1:] if ia < ib else argv[ib + 1:ia]
    if len(A) < 2 or len(B) < 2:
        sys.exit('compare_oedometer_builds.py: at least two runs (seeds) per build')
    runs = {d: load(d) for d in A + B}
    lo = max(p[0][0] for p in runs.values())
    hi = min(p[-1][0] for p in runs.values())
    if not hi > lo:
        sys.exit('compare_oedometer_builds.py: the runs share no stress range')
    grid = [lo + (hi - lo) * i / 40 for i in range(41)]
    curves = {d: [(interp(runs[d], x, 0), interp(runs[d], x, 1)) for x in grid] for d in runs}

    def ratios(ga, gb, col):
        out = []
        for g in range(len(grid)):
            ma, sa = mean_sd([curves[d][g][col] for d in ga])
            mb, sb = mean_sd([curves[d][g][col] for d in gb])
            sd = math.sqrt((sa * sa * (len(ga) - 1) + sb * sb * (len(gb) - 1)) / (len(ga) + len(gb) - 2))
            out.append((ma, mb, sd, abs(ma - mb) / sd if sd > 0 else (0.0 if ma == mb else float('inf'))))
        return out

    res = [ratios(A, B, 0), ratios(A, B, 1)]
    worst = [max(r[3] for r in res[0]), max(r[3] for r in res[1])]
    everyone = A + B
    pvals = []
    for col in (0, 1):
        splits = [set(c) for c in itertools.combinations(everyone, len(A))]
        stats = [max(r[3] for r in ratios([d for d in everyone if d in c], [d for d in everyone if d not in c], col))
                 for c in splits]
        pvals.append(sum(1 for t in stats if t >= worst[col] - 1e-12) / len(stats))
    table = [[grid[g]] + list(res[0][g]) + list(res[1][g]) for g in range(len(grid))]
    print(f"builds A ({len(A)} runs) and B ({len(B)} runs), sigma_z {10**lo/1e3:.3g} kPa to {10**hi/1e6:.3g} MPa")
    print("| sigma_z | e A | e B | sd seeds | ratio | broken A | broken B | sd seeds | ratio |")
    print("|---|---|---|---|---|---|---|---|---|")
    for line in table[::8]:
        x, ea, eb, es, er, ba, bb, bs, br = line
        print(f"| {10**x/1e6:.3g} MPa | {ea:.3f} | {eb:.3f} | {es:.3f} | {er:.2f} | {ba:.3f} | {bb:.3f} | {bs:.3f} | {br:.2f} |")
    print(f"largest |mean A - mean B| / sd of the seeds over the range: e {worst[0]:.2f}, broken ratio {worst[1]:.2f}")
    print(f"permutation test of the largest ratio ({math.comb(len(A) + len(B), len(A))} splits): p = {pvals[0]:.2f} (e), "
          f"{pvals[1]:.2f} (broken ratio)")


if __name__ == '__main__':
    main(sys.argv[1:])
