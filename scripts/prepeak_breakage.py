#!/usr/bin/env python3
"""Issue 29 item 1: is a grain soft before its peak because it is elastically soft, or because it
breaks bonds before its peak? For each crushing series folder (results.h5 with the per-test
curves), over its valid tests (medians):

- the top platen force at 0.25 / 0.5 / 1.0 / 1.3 % strain (over every test that got there, valid
  or not: the curve before the peak does not depend on how the test ended), beside the continuum Hertz sphere of the
  bonded material between two rigid platens, F = (4/3) E* sqrt(D/2) (eps D / 2)^(3/2),
  E* = E / (1 - nu^2) (Johnson 1985, Contact Mechanics, Eq. 4.22 with one body rigid; each platen
  takes half the approach eps D), E and nu from `crushlab calibrate` (docs/calibration.md:
  uniaxial reference 37.5 GPa, 0.121);
- the first bond broken after the release: the strain and the force of the last sample before it
  broke (the sample after it may already be past a force drop), that force over the peak, and
  the failure mode of the bonds broken by that sample (the share in shear, by bond) and by the peak;
- the bonds broken (after the release) at half the peak force and at the peak.

With --paired REF, each series is also compared test by test (same test index, same seed) with
the series REF: the median ratio of the forces at the same strains.

  /usr/bin/python3 scripts/prepeak_breakage.py [--E 37.5e9] [--nu 0.121] [--paired REF] SERIES...
"""
import argparse
import math

import h5py
import numpy as np

LEVELS = [0.0025, 0.005, 0.010, 0.013]


def tests(folder, valid_only=True):
    """{index: (strain, force_top, broken tension, broken shear)} of the (valid) tests of a series."""
    f = h5py.File(folder + '/results.h5', 'r')
    valid = f['table/valid'][:]
    index = f['table/index'][:]
    out = {}
    for i, k in zip(index, valid):
        g = f['tests'].get('test_%04d' % i)
        if g is None or (valid_only and not k) or 'strain' not in g:
            continue
        out[int(i)] = (g['strain'][:], g['force_top'][:], g['broken_ratio_tension'][:], g['broken_ratio_shear'][:])
    return out


def diameter(folder):
    import json
    s = json.load(open(folder + '/summary.json'))
    for key in ('diameter_m', 'grain_diameter_m'):
        if key in s:
            return float(s[key])
    return float(s['grain']['diameter_m'])


def hertz_sphere(E, nu, D, eps):
    Es = E / (1 - nu * nu)
    return 4.0 / 3.0 * Es * math.sqrt(D / 2) * (eps * D / 2) ** 1.5


def at(e, F, level):
    return np.interp(level, e, F) if e.max() >= level else np.nan


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--E', type=float, default=37.5e9)
    ap.add_argument('--nu', type=float, default=0.121)
    ap.add_argument('--paired', default=None)
    ap.add_argument('series', nargs='+')
    a = ap.parse_args()
    ref = tests(a.paired, valid_only=False) if a.paired else None
    for folder in a.series:
        T = tests(folder)
        every = tests(folder, valid_only=False)
        try:
            D = diameter(folder)
        except (KeyError, OSError):
            D = float('nan')
        F_at = np.array([[at(e, F, L) for L in LEVELS] for (e, F, _, _) in every.values()])
        first, mode, half, peak = [], [], [], []
        for (e, F, bt, bs) in T.values():
            bt, bs = bt - bt[0], bs - bs[0]
            b = bt + bs
            ip = int(np.argmax(F))
            ih = int(np.argmax(F >= 0.5 * F[ip]))
            half.append(b[ih])
            peak.append(b[ip])
            if (b > 0).any():
                j = int(np.argmax(b > 0))  # the first sample with a broken bond: after the break
                k = max(j - 1, 0)          # the last sample before it: strain and force at the break
                first.append((e[k], F[k], F[k] / F[ip], e[ip], F[ip]))
                mode.append((bt[j], bs[j], bt[ip], bs[ip]))
        first = np.array(first)
        print('%s (%d valid of %d tests, D = %.3g mm)' % (folder, len(T), len(every), D * 1e3))
        print('  F_top at ' + ' / '.join('%.2f' % (100 * L) for L in LEVELS) + ' % strain: ' +
              ' / '.join('%.0f' % v for v in np.nanmedian(F_at, axis=0)) + ' N; continuum Hertz sphere (E %.3g GPa, nu %.3g): '
              % (a.E / 1e9, a.nu) + ' / '.join('%.0f' % hertz_sphere(a.E, a.nu, D, L) for L in LEVELS) + ' N')
        if len(first):
            m = np.array(mode)
            print('  first bond broken at %.2f %% strain, %.1f N = %.0f %% of the peak; peak %.2f %%, %.0f N'
                  % (100 * np.median(first[:, 0]), np.median(first[:, 1]), 100 * np.median(first[:, 2]),
                     100 * np.median(first[:, 3]), np.median(first[:, 4])))
            print('  failure mode of the bonds broken by the first sample with a break: %.0f %% in shear (tests with'
                  ' shear only / tension only / both: %d / %d / %d); of those broken by the peak: %.0f %% in shear'
                  % (100 * m[:, 1].sum() / (m[:, 0] + m[:, 1]).sum(), np.sum((m[:, 0] == 0) & (m[:, 1] > 0)),
                     np.sum((m[:, 0] > 0) & (m[:, 1] == 0)), np.sum((m[:, 0] > 0) & (m[:, 1] > 0)),
                     100 * m[:, 3].sum() / (m[:, 2] + m[:, 3]).sum()))
        print('  bonds broken after the release: %.2f %% at half the peak force, %.2f %% at the peak'
              % (100 * np.median(half), 100 * np.median(peak)))
        if ref is not None and folder != a.paired:
            r = []
            np.seterr(divide="ignore", invalid="ignore")
            for i, (e, F, _, _) in every.items():
                if i in ref:
                    e0, F0 = ref[i][0], ref[i][1]
                    r.append([at(e, F, L) / at(e0, F0, L) for L in LEVELS])
            r = np.array(r)
            print('  paired with %s (%d tests): force ratio at the same strains ' % (a.paired, len(r)) +
                  ' / '.join('%.2f (n %d)' % (np.nanmedian(r[:, k]), np.sum(~np.isnan(r[:, k]))) for k in range(len(LEVELS))))


if __name__ == '__main__':
    main()
