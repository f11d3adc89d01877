#!/usr/bin/env python3
"""A finished crushing study beside the report, with its sampling uncertainty.

Usage: python3 scripts/study_table.py <study results folder> [<more> ...] [--reference LABEL]

For every variant (variants/<label>/{tests.csv, summary.json}, as `crushlab study` writes them) and
the report's values that the study file gives it (the study's summary.json `report` blocks):
- n valid / n run / resting poses, the Weibull modulus m and sigma0 with 95 % bootstrap intervals,
  sigma_mean +- its standard error (over poses), R^2 of the Weibull plot. The bootstrap resamples
  resting poses, not tests (2000 resamples, seed 1): after the drop a grain rests in one of a few
  stable poses (13-20 for 96 tests of the Table 2 grains: the report's step-1 rotation loads one
  great circle of the grain, docs/crush_results.md), tests in one pose differ only by a spin about
  the load, and their strengths are near-replicates, so the pose is the independent unit. A pose
  is the rest orientation's (beta, gamma) rounded to 1e-3 rad (tests.csv); with
  drop.initial_rotation = "uniform" the 2 mm grain still rests in only 26 poses for 96 tests. The
  variants of one study on one grain crush the same seeds, so the same poses (the drop is a rigid
  clump's): then the ratio to the reference resamples the poses once for both (paired); variants
  whose pose sets differ (other grains: sizes, resolutions) are resampled each on its own. The
  estimator is crushlab's own (dem/analysis/weibull.cpp, as the report: McDowell 2001, survival
  P_s(i) = 1 - i/(n+1) of the ascending strengths, least squares of ln ln(1/P_s) on ln sigma;
  sigma0 = exp(-intercept/m));
- the report's sampling uncertainty: its m and sigma0 are estimates from n_report tests too. A
  parametric bootstrap (2000 samples of n_report Weibull(m_report, sigma0_report) strengths, the
  same estimator) gives the spread the report's own numbers would have; the difference ours -
  report is "beyond sampling" (marked **) when the 95 % interval of (our resample - report
  resample) excludes 0;
- the ratio of sigma0 to the study's reference variant (--reference, default "reference"; or the
  first variant) with its bootstrap interval, beside the report's ratio.
Prints Markdown. The build of every variant is named (a study resumed with a newer build can hold
variants of different builds).
"""
import csv, json, math, os, random, sys


def weibull_fit(s):
    """crushlab's estimator: returns m, sigma0, R^2 of the Weibull plot."""
    s = sorted(s)
    n = len(s)
    xs = [math.log(v) for v in s]
    ys = [math.log(math.log(1.0 / (1.0 - (i + 1) / (n + 1)))) for i in range(n)]
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    syy = sum((y - my) ** 2 for y in ys)
    m = sxy / sxx
    return m, math.exp(mx - my / m), (sxy * sxy / (sxx * syy) if syy > 0 else float('nan'))


def pose_of(row):
    return (round(float(row['beta_rad']), 3), round(float(row['gamma_rad']), 3))


def by_pose(rows):
    """{pose: [strengths of its valid tests in MPa]}"""
    g = {}
    for r in rows:
        if r['valid'] == '1':
            g.setdefault(pose_of(r), []).append(float(r['strength_Pa']) / 1e6)
    return g


def pose_resamples(poses, B=2000, seed=1):
    """B bootstrap resamples of the pose list (each a list of poses, with repetition), seed fixed."""
    rng = random.Random(seed)
    return [[rng.choice(poses) for _ in poses] for _ in range(B)]


def fits_of_resamples(groups, samples):
    """(m, sigma0) of each resample of poses, over the valid tests of the poses drawn (a pose this
    variant has no valid test in adds nothing); resamples with fewer than two distinct values skipped."""
    out = []
    for sample in samples:
        t = [v for p in sample for v in groups.get(p, [])]
        if len(set(t)) < 2:
            out.append(None)
            continue
        m, s0, _ = weibull_fit(t)
        out.append((m, s0))
    return out


def resample_fits(draw, B=2000, seed=1):
    rng = random.Random(seed)
    out = []
    while len(out) < B:
        t = draw(rng)
        if len(set(t)) < 2:
            continue  # one distinct value has no Weibull slope
        m, s0, _ = weibull_fit(t)
        out.append((m, s0))
    return out


def interval(v):
    v = sorted(v)
    return v[int(0.025 * len(v))], v[min(len(v) - 1, int(0.975 * len(v)))]


def load_variant(folder):
    rows = list(csv.DictReader(open(os.path.join(folder, 'tests.csv'))))
    summary = json.load(open(os.path.join(folder, 'summary.json')))
    s = [float(r['strength_Pa']) / 1e6 for r in rows if r['valid'] == '1']
    return rows, summary, s, by_pose(rows)


def fmt(v, d=2):
    return '-' if v is None or (isinstance(v, float) and not math.isfinite(v)) else f'{v:.{d}f}'


def study_table(folder, ref_label):
    st = json.load(open(os.path.join(folder, 'summary.json')))
    if st.get('protocol') != 'crush':
        sys.exit(f'study_table.py: {folder}: protocol {st.get("protocol")!r}; only crushing studies are tabled here')
    var = {}
    for v in st['variants']:
        vf = os.path.join(folder, v['folder'])
        if v['status'] != 'done' or not os.path.exists(os.path.join(vf, 'tests.csv')):
            var[v['label']] = None
            continue
        rows, summ, s, groups = load_variant(vf)
        var[v['label']] = dict(v=v, rows=rows, summ=summ, s=s, groups=groups)
    labels = [v['label'] for v in st['variants']]
    # the variants that rest in the reference's poses (the same grain and seeds) share one set of
    # pose resamples, so that their ratios are paired; any other variant resamples its own poses
    # (then the ratio's interval pairs independent resamples)
    # (the poses of all tests, valid or not: a pose whose tests were all rejected still counts)
    for x in var.values():
        if x:
            x['poses'] = {pose_of(r) for r in x['rows']}
    ref_poses = next((x['poses'] for l, x in var.items() if x and l == ref_label), None)
    if ref_poses is None:
        ref_poses = next((x['poses'] for x in var.values() if x), set())
    shared = pose_resamples(sorted(ref_poses))
    for x in var.values():
        if x:
            x['paired'] = x['poses'] == ref_poses
            x['boot'] = fits_of_resamples(x['groups'], shared if x['paired'] else pose_resamples(sorted(x['poses']), seed=3))
    ref = ref_label if ref_label in var and var[ref_label] else next((l for l in labels if var[l]), None)
    print(f"### {st['study']} (`{st['study_file']}`, base `{st['base']}`)\n")
    print('| variant | n valid / run / poses | report n | m [95 %] | report m | sigma0 MPa [95 %] | report sigma0 | '
          'sigma_mean MPa | report | R^2 | sigma0 / ref [95 %] | report ratio | build |')
    print('|---|---|---:|---|---:|---|---:|---|---:|---:|---|---:|---|')
    notes = []
    rep_ref = (var[ref]['v'].get('report') or {}) if ref else {}
    for l in labels:
        x = var[l]
        if x is None:
            print(f'| {l} | not run | | | | | | | | | | | |')
            continue
        s, rep = x['s'], x['v'].get('report') or {}
        m, s0, r2 = weibull_fit(s)
        boot = [b for b in x['boot'] if b]
        (ml, mh), (sl, sh) = interval([b[0] for b in boot]), interval([b[1] for b in boot])
        mean = sum(s) / len(s)
        # standard error of the mean over poses: the pose means' spread, weighted by their tests
        G = list(x['groups'].values())
        k = len(G)
        sem = (math.sqrt(sum((len(g) * (sum(g) / len(g) - mean)) ** 2 for g in G) * k / (k - 1)) / len(s)
               if k > 1 else float('nan'))
        flags = {}
        if 'm' in rep and 'sigma0_MPa' in rep and 'n_valid' in rep:
            mr, s0r, nr = rep['m'], rep['sigma0_MPa'], int(rep['n_valid'])
            # the report's own spread: Weibull(mr, s0r) samples of its size (inverse transform)
            pb = resample_fits(lambda rng: [s0r * (-math.log(1 - rng.random())) ** (1 / mr) for _ in range(nr)], seed=2)
            for k, name in ((0, 'm'), (1, 'sigma0')):
                d = interval([a[k] - b[k] for a, b in zip(x['boot'], pb) if a])
                flags[name] = not (d[0] <= 0 <= d[1])
                if flags[name]:
                    ours, theirs = (m, mr) if k == 0 else (s0, s0r)
                    notes.append(f'{l}: {name} {ours:.2f} against the report\'s {theirs:.2f}, difference '
                                 f'[{d[0]:.2f}, {d[1]:.2f}] (95 %, both samplings) excludes 0')
        ratio, rr = '-', '-'
        if ref and l != ref:
            y = var[ref]
            rb = interval([a[1] / b[1] for a, b in zip(x['boot'], y['boot']) if a and b])
            ratio = f'{s0 / weibull_fit(y["s"])[1]:.2f} [{rb[0]:.2f}, {rb[1]:.2f}]'
            if 'sigma0_MPa' in rep and 'sigma0_MPa' in rep_ref:
                rr = f"{rep['sigma0_MPa'] / rep_ref['sigma0_MPa']:.2f}"
        star = lambda k: '**' if flags.get(k) else ''
        b = x['summ'].get('build', {}).get('git', 'not recorded')
        print(f"| {l} | {len(s)} / {len(x['rows'])} / {len(x['groups'])} | {rep.get('n_valid', '-')} | {star('m')}{m:.2f}{star('m')} [{ml:.2f}, {mh:.2f}] | "
              f"{fmt(rep.get('m'))} | {star('sigma0')}{s0:.2f}{star('sigma0')} [{sl:.2f}, {sh:.2f}] | {fmt(rep.get('sigma0_MPa'))} | "
              f"{mean:.2f} ± {sem:.2f} | {fmt(rep.get('sigma_mean_MPa'))} | {r2:.3f} | {ratio} | {rr} | {b} |")
    print()
    if notes:
        print('Beyond the sampling uncertainty (** above):\n')
        for n in notes:
            print(f'- {n}')
        print()


if __name__ == '__main__':
    args = sys.argv[1:]
    ref = 'reference'
    if '--reference' in args:
        i = args.index('--reference')
        ref = args[i + 1]
        del args[i:i + 2]
    if not args:
        sys.exit(__doc__)
    for f in args:
        if not os.path.exists(os.path.join(f, 'summary.json')):
            sys.exit(f'study_table.py: {f}: no summary.json (not a finished crushlab study folder)')
        study_table(f, ref)
