#!/usr/bin/env python3
"""Two crushing series of the same case and seeds side by side: valid counts, Weibull m and sigma0
(regression on the Weibull plot with Bernard median ranks, 95% bootstrap intervals over the resting
poses — the independent unit, scripts/study_table.py — not over tests), mean strength,
strain at the peak, energy residuals, time step, CPU time; two-sample Kolmogorov-Smirnov test on
the valid strengths and two-proportion z test on the valid fractions (both treat tests as
independent, so with tests in few poses their p-values are too small); the build that made each. Usage: python3 scripts/compare_series.py <series dir A> <series dir B>
(each with tests.csv and summary.json, as written by crushlab crush)."""
import csv, json, math, os, sys, random
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from study_table import by_pose, pose_resamples
def load(d):
    r = list(csv.DictReader(open(d + '/tests.csv')))
    return r, json.load(open(d + '/summary.json'))
def ks(a, b):
    a, b = sorted(a), sorted(b); i = j = 0; d = 0
    while i < len(a) and j < len(b):
        if a[i] <= b[j]: i += 1
        else: j += 1
        d = max(d, abs(i / len(a) - j / len(b)))
    ne = len(a) * len(b) / (len(a) + len(b)); lam = (math.sqrt(ne) + 0.12 + 0.11 / math.sqrt(ne)) * d
    p = 2 * sum((-1) ** (k - 1) * math.exp(-2 * k * k * lam * lam) for k in range(1, 100))
    return d, max(0, min(1, p))
def weib(s):  # regression on the Weibull plot, median ranks (Bernard)
    s = sorted(s); n = len(s)
    xs = [math.log(v) for v in s]; ys = [math.log(-math.log(1 - (i + 0.7) / (n + 0.4))) for i in range(n)]
    mx, my = sum(xs) / n, sum(ys) / n
    m = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    return m, math.exp(mx - my / m)
def boot(groups, B=2000):
    """Intervals of m and sigma0 over B resamples of the resting poses (seed 1)."""
    ms = []; s0 = []
    for sample in pose_resamples(sorted(groups), B):
        t = [v for p in sample for v in groups[p]]
        if len(set(t)) < 2: continue  # a resample of one value has no Weibull slope: skipped
        m, q = weib(t); ms.append(m); s0.append(q)
    ms.sort(); s0.sort(); b = len(ms)
    return (ms[int(.025 * b)], ms[int(.975 * b)]), (s0[int(.025 * b)], s0[int(.975 * b)])
out = {}
for name, d in [('A', sys.argv[1]), ('B', sys.argv[2])]:
    r, sm = load(d)
    v = [x for x in r if x['valid'] == '1']
    s = [float(x['strength_Pa']) / 1e6 for x in v]
    if len(set(s)) < 2:
        sys.exit(f"compare_series.py: {d}: {len(v)} valid test(s) with {len(set(s))} distinct strength(s): "
                 "a Weibull fit needs at least two different strengths")
    m, s0 = weib(s); groups = by_pose(r); (ml, mh), (sl, sh) = boot(groups)
    mean = sum(s) / len(s); sd = math.sqrt(sum((x - mean) ** 2 for x in s) / (len(s) - 1))
    eps = sorted(float(x['strain_at_peak']) for x in v)
    en = sorted(float(x['energy_relative_error']) for x in r)
    wall = sum(float(x['wall_time_s']) for x in r)
    print(f"{name}: valid {len(v)}/{len(r)} in {len(groups)} poses; summary m {sm['weibull']['m']:.3f} sigma0 {sm['weibull']['sigma0_Pa']/1e6:.2f} MPa;"
          f" regression m {m:.2f} [{ml:.2f}, {mh:.2f}] sigma0 {s0:.2f} [{sl:.2f}, {sh:.2f}] MPa; mean {mean:.2f} +- {sd/math.sqrt(len(s)):.2f} MPa;"
          f" median strain at peak {eps[len(eps)//2]:.4f}; energy error median {en[len(en)//2]:.2e} max {en[-1]:.2e};"
          f" dt {r[0]['time_step_min_s']} s; steps median {sorted(int(x['compression_steps']) for x in r)[len(r)//2]}; CPU {wall/60:.1f} min")
    b = sm.get('build', {})
    print(f"   build: {b.get('git', 'not recorded (before provenance)')} {b.get('flags', '')} SIMD {b.get('simd_target', '-')}")
    out[name] = s
    out[name + 'n'] = (len(v), len(r))
d, p = ks(out['A'], out['B'])
print(f"two-sample KS on the valid strengths: D = {d:.3f}, p = {p:.2f}")
(va, na), (vb, nb) = out['An'], out['Bn']
pool = (va + vb) / (na + nb)
se = math.sqrt(pool * (1 - pool) * (1 / na + 1 / nb))
z = 0.0 if se == 0 else (va / na - vb / nb) / se
print(f"two-proportion z test on the valid fractions: {va}/{na} against {vb}/{nb}, z = {z:.2f}, "
      f"p = {math.erfc(abs(z) / math.sqrt(2)):.2f}")
