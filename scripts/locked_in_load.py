#!/usr/bin/env python3
"""The locked-in load a grain file brings into a crushing test (docs/study_results.md).

Usage: /usr/bin/python3 scripts/locked_in_load.py <grain file> [...] [--E 90e9 --nu 0.08 --strength 465e6 --lambda 0.5]

A generated grain's bonded micrograins overlap (generation contact modulus 10 MPa at 1 kPa,
report §2). In the test they meet at E: each bonded pair's overlap u then carries the Hertz force
F = 4/3 E* sqrt(R~) u^(3/2), E* = E / (2 (1 - nu^2)), R~ = r_i r_j / (r_i + r_j) (report Eq. 8 for
equal materials), until the bonds stretch to hold the micrograins together. This prints, over the
grain's bonds, the overlaps and F over the bond's capacity sigma_c A (A = pi (lambda min(r_i, r_j))^2):
an upper bound of the share of the bond strength that the release uses up (the bond takes F
only where the overlap cannot relax; dynamic overshoot at the release can add to it).
Defaults: report Table 3.
"""
import math, sys


def arg(name, default):
    return float(sys.argv[sys.argv.index(name) + 1]) if name in sys.argv else default


def main():
    files = [a for i, a in enumerate(sys.argv[1:], 1) if not a.startswith('--') and not sys.argv[i - 1].startswith('--')]
    if not files:
        sys.exit(__doc__)
    E, nu, sc, lam = arg('--E', 90e9), arg('--nu', 0.08), arg('--strength', 465e6), arg('--lambda', 0.5)
    Es = E / (2 * (1 - nu * nu))
    for f in files:
        balls, bonds = [], []
        for line in open(f):
            w = line.split()
            if w and w[0] == 'ball':
                balls.append([float(v) for v in w[1:5]])
            elif w and w[0] == 'bond':
                bonds.append((int(w[1]), int(w[2])))
        over, share = [], []
        for i, j in bonds:
            (xi, yi, zi, ri), (xj, yj, zj, rj) = balls[i], balls[j]
            u = ri + rj - math.dist((xi, yi, zi), (xj, yj, zj))
            F = 4 / 3 * Es * math.sqrt(ri * rj / (ri + rj)) * max(u, 0.0) ** 1.5
            over.append(u)
            share.append(F / (sc * math.pi * (lam * min(ri, rj)) ** 2))
        over.sort()
        share.sort()
        q = lambda v, p: v[min(len(v) - 1, int(p * len(v)))]
        print(f'{f}: {len(balls)} micrograins, {len(bonds)} bonds; overlap median {q(over, .5) * 1e6:.2f} um, max {over[-1] * 1e6:.2f} um; '
              f'{sum(u < 0 for u in over)} bonds across a gap; Hertz force at E / bond capacity: median {q(share, .5):.3f}, '
              f'90 % {q(share, .9):.3f}, max {share[-1]:.3f}')


if __name__ == '__main__':
    main()
