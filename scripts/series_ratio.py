#!/usr/bin/env python3
"""sigma0 and m of crushing series outside a study, each against a reference series, with the
sampling uncertainty of scripts/study_table.py: 95 % bootstrap intervals over the resting poses
(2000 resamples, seed 1), paired with the reference when the two rest in the same poses (the same
grain and seeds: the drop is a rigid clump's, so bond variations do not move it).

  python3 scripts/series_ratio.py <reference series> <series> [<series> ...]

Prints one Markdown row per series: n valid / run / poses, m [95 %], sigma0 MPa [95 %], the
ratio sigma0 / reference sigma0 [95 %], and the build.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study_table import (fits_of_resamples, interval, load_variant, pose_of, pose_resamples,  # noqa: E402
                         weibull_fit)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    ref_folder, folders = sys.argv[1], sys.argv[2:]
    ref_rows, _, ref_s, ref_groups = load_variant(ref_folder)
    ref_poses = {pose_of(r) for r in ref_rows}
    shared = pose_resamples(sorted(ref_poses))
    ref_boot = fits_of_resamples(ref_groups, shared)
    ref_s0 = weibull_fit(ref_s)[1]
    print('| series | n valid / run / poses | m [95 %] | sigma0 MPa [95 %] | sigma0 / reference [95 %] | paired | build |')
    print('|---|---|---|---|---|---|---|')
    for folder in [ref_folder] + folders:
        rows, summary, s, groups = load_variant(folder)
        poses = {pose_of(r) for r in rows}
        paired = poses == ref_poses
        boot = ref_boot if folder == ref_folder else fits_of_resamples(groups, shared if paired else pose_resamples(sorted(poses), seed=3))
        m, s0, _ = weibull_fit(s)
        good = [b for b in boot if b]
        (ml, mh), (sl, sh) = interval([b[0] for b in good]), interval([b[1] for b in good])
        if folder == ref_folder:
            ratio = '-'
        else:
            rb = interval([a[1] / b[1] for a, b in zip(boot, ref_boot) if a and b])
            ratio = f'{s0 / ref_s0:.2f} [{rb[0]:.2f}, {rb[1]:.2f}]'
        build = summary.get('build', {}).get('git', 'not recorded')
        print(f'| {folder} | {len(s)} / {len(rows)} / {len(groups)} | {m:.2f} [{ml:.2f}, {mh:.2f}] | '
              f'{s0:.2f} [{sl:.2f}, {sh:.2f}] | {ratio} | {"yes" if paired else "no"} | {build} |')


if __name__ == '__main__':
    main()
