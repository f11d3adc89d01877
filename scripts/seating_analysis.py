#!/usr/bin/env python3
"""Where the platen travel goes before the peak of a crushing test (issue 29, item 1).

Usage: /usr/bin/python3 scripts/seating_analysis.py <crush results folder> [E_Pa nu]
(a folder with results.h5, tests.csv, summary.json as `crushlab crush` writes them; needs h5py and
numpy; E and nu of the micrograins default to the report's Table 3: 90 GPa, 0.08).

For every valid test, from its record (force_top, strain, energies) and the platen contacts the
test keeps at half its peak force:
- peak strain as recorded (zero = the top platen's height when it was placed on the resting clump,
  before the release), and re-zeroed at the first sample with F_top above 1 % / 5 % of the peak
  (the "dead" travel before the platen carries load);
- the share of the platen work since the first sample that is stored in the bonds and in the
  contacts at half the peak (strain-energy gains; the locked-in energy of the release is the
  first sample's and is subtracted);
- the Hertz overlaps of the platen contacts at half the peak, from their forces: rigid plane,
  delta = (9 F^2 / (16 E*^2 R))^(1/3), E* = E/(1 - nu^2) (the default "rigid_hertz" platen law,
  dem/contact/pair_properties.hpp), their energy 2/5 F delta against the contacts' energy gain,
  and (largest overlap at the base + at the top) against the platen travel at half the peak;
- the number of micrograins touching each platen there.
Prints medians and means over the valid tests.
"""
import csv, json, math, sys

import h5py
import numpy as np


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    E = float(sys.argv[2]) if len(sys.argv) > 2 else 90e9
    nu = float(sys.argv[3]) if len(sys.argv) > 3 else 0.08
    Es = E / (1 - nu * nu)
    D = json.load(open(d + '/summary.json'))['grain_diameter_m']
    valid = {int(r['test']) for r in csv.DictReader(open(d + '/tests.csv')) if r['valid'] == '1'}
    f = h5py.File(d + '/results.h5', 'r')
    cols = {k: [] for k in ('peak', 'rezero1', 'rezero5', 'dead1', 'bonds', 'contacts', 'platen_energy', 'overlap_travel',
                            'n_base', 'n_top', 'strain_half')}
    for name in sorted(f['tests']):
        if int(name[5:]) not in valid:
            continue
        g = f['tests'][name]
        e, F = g['strain'][:], g['force_top'][:]
        k = int(np.argmax(F))
        Fp = F[k]
        z1, z5 = e[np.argmax(F > 0.01 * Fp)], e[np.argmax(F > 0.05 * Fp)]
        h = int(np.argmax(F >= 0.5 * Fp))
        W = g['energy/work_top_platen'][:]
        dW = W[h] - W[0]
        SB, SC = g['energy/strain_bonds'][:], g['energy/strain_contacts'][:]
        c = g['platen_contacts/half_peak']
        Fc = np.linalg.norm(c['force'][:], axis=1)
        R, wall = c['radius'][:], c['wall'][:]
        delta = (9 * Fc ** 2 / (16 * Es ** 2 * R)) ** (1 / 3)
        travel = e[h] * D
        cols['peak'].append(e[k])
        cols['rezero1'].append(e[k] - z1)
        cols['rezero5'].append(e[k] - z5)
        cols['dead1'].append(z1)
        cols['bonds'].append((SB[h] - SB[0]) / dW if dW > 0 else np.nan)
        cols['contacts'].append((SC[h] - SC[0]) / dW if dW > 0 else np.nan)
        cols['platen_energy'].append((0.4 * Fc * delta).sum() / (SC[h] - SC[0]) if SC[h] > SC[0] else np.nan)
        cols['overlap_travel'].append(sum(delta[wall == w].max() for w in (0, 1) if (wall == w).any()) / travel
                                      if travel > 0 else np.nan)
        cols['n_base'].append((wall == 0).sum())
        cols['n_top'].append((wall == 1).sum())
        cols['strain_half'].append(e[h])
    text = {
        'peak': 'strain at the peak (as recorded)',
        'rezero1': 'strain at the peak, zero at F_top > 1 % of the peak',
        'rezero5': 'strain at the peak, zero at F_top > 5 % of the peak',
        'dead1': 'travel before F_top > 1 % of the peak (strain)',
        'strain_half': 'strain at half the peak',
        'bonds': 'bond strain-energy gain / platen work, at half the peak',
        'contacts': 'contact strain-energy gain / platen work, at half the peak',
        'platen_energy': 'Hertz energy of the platen contacts / contact energy gain',
        'overlap_travel': '(largest base + top platen overlap) / platen travel',
        'n_base': 'micrograins touching the base platen at half the peak',
        'n_top': 'micrograins touching the top platen at half the peak',
    }
    print(f'{d}: {len(cols["peak"])} valid tests, D = {D * 1e3:g} mm, E = {E / 1e9:g} GPa, nu = {nu:g}')
    print('| quantity | median | mean |\n|---|---:|---:|')
    for k, t in text.items():
        v = np.array(cols[k], dtype=float)
        print(f'| {t} | {np.nanmedian(v):.4g} | {np.nanmean(v):.4g} |')


if __name__ == '__main__':
    main()
