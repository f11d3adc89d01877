#!/usr/bin/env python3
"""Force-strain curves of crushing tests against the same tests of a reference series (report §3.2's
SmallStrainRate / SmallTimestep checks, Fig. 20): tests are paired by index, which is the same seed
and so the same resting pose when the drop phase is the same (a compression-only change: platen
velocity, compression time step, maximum strain).

  python3 scripts/validation_curves.py <reference series> <series> [<series> ...] [--svg out.svg]

Prints one Markdown row per test of each series and its reference twin: the force at 0.5 / 1 / 1.5
/ 2 / 2.5 / 3 % strain, the peak force and the strain at it (within the shorter of the two runs'
strain ranges, so that a run stopped earlier is compared over what both ran), and the broken-bond
fraction at that peak. The optional SVG overlays the curves.
"""
import sys

import h5py
import numpy as np

STRAINS = [0.005, 0.01, 0.015, 0.02, 0.025, 0.03]


def curves(folder):
    out = {}
    with h5py.File(folder + '/results.h5', 'r') as f:
        build = f.attrs.get('build_git', b'')
        build = build.decode() if isinstance(build, bytes) else str(build)
        for name, g in f['tests'].items():
            i = int(name.split('_')[1])
            force = 0.5 * (np.asarray(g['force_top']) + np.asarray(g['force_bottom']))
            out[i] = (np.asarray(g['strain']), force, np.asarray(g['broken_ratio']))
    return out, build


def at(strain, y, e):
    if e > strain[-1]:
        return float('nan')
    return float(np.interp(e, strain, y))


def peak_within(c, emax):
    strain, force, broken = c
    k = strain <= emax
    j = int(np.argmax(np.where(k, force, -np.inf)))
    return force[j], strain[j], broken[j]


def main():
    args = sys.argv[1:]
    svg = None
    if '--svg' in args:
        k = args.index('--svg')
        svg = args[k + 1]
        del args[k:k + 2]
    if len(args) < 2:
        sys.exit(__doc__)
    ref, ref_build = curves(args[0])
    print('| series | test | ' + ' | '.join(f'F at {100 * e:g} % [N]' for e in STRAINS) +
          ' | peak F [N] (within both ranges) | strain at peak | broken at peak | build |')
    print('|---|---|' + '---|' * len(STRAINS) + '---|---|---|---|')
    plots = []
    for folder in args[1:]:
        run, build = curves(folder)
        for i in sorted(run):
            if i not in ref:
                continue
            emax = min(run[i][0][-1], ref[i][0][-1])
            for name, c, b in ((args[0], ref[i], ref_build), (folder, run[i], build)):
                p = peak_within(c, emax)
                cells = ' | '.join(f'{at(c[0], c[1], e):.1f}' for e in STRAINS)
                print(f'| {name} | {i} | {cells} | {p[0]:.1f} | {100 * p[1]:.2f} % | {100 * p[2]:.1f} % | {b} |')
            plots.append((folder, i, run[i]))
    if svg:
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 4.5))
        done = set()
        for folder, i, c in plots:
            if i not in done:
                ax.plot(100 * ref[i][0], ref[i][1], color='0.6', lw=1, label='reference' if not done else None)
                done.add(i)
            ax.plot(100 * c[0], c[1], lw=1, label=f'{folder.rstrip("/").split("/")[-1]} test {i}')
        ax.set_xlabel('strain [%]')
        ax.set_ylabel('platen force (mean of both) [N]')
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(svg)


if __name__ == '__main__':
    main()
