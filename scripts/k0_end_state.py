#!/usr/bin/env python3
"""K0 of our committed oedometer records up to the report's end state (issue 29, item 2).

    python3 scripts/k0_end_state.py [docs/oedometer_runs]

1. The report's end state from its own numbers: Table 2 micrograin volumes per grain (normal
   resolution), Table 13 grain counts and h0, the stop at 0.375 h0 (§4.2), the 16 mm box:
   e_end = A (0.375 h0) / V_micro - 1.
2. Our K0 as oedometer-report fits it (least-squares slope of (sigma_x + sigma_y)/2 on sigma_z,
   with intercept, records with sigma_z > 0 after the dilatancy branch), over the records up to
   the first one whose overall void ratio reaches the report's e_end (matched e), and up to
   the first one reaching a given sigma_z (matched stress), and over the whole run; a 95 %
   interval from a block bootstrap over load steps (the records of a load step resampled together).
Standard library only; reads records.csv and report/summary.json of each run.
"""
import csv, json, math, os, random, sys

BOOT = 400  # bootstrap resamples

ROOT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "docs", "oedometer_runs")

# Report Table 2 (normal resolution): V_micro per grain [mm^3], micrograins per grain.
V = {2: 2.584, 3: 8.807, 4: 21.707}
N = {2: 48, 3: 155, 4: 365}
# Report Table 13: grain counts (2/3/4 mm), micrograins, h0 [mm]
T13 = {"dense": ((196, 70, 12), 24638, 20.5), "loose": ((40, 70, 12), 17150, 17.6)}
A = 16.0 * 16.0  # mm^2


def report_end_state():
    out = {}
    for name, (counts, n_micro, h0) in T13.items():
        vm = sum(c * V[d] for c, d in zip(counts, (2, 3, 4)))
        nm = sum(c * N[d] for c, d in zip(counts, (2, 3, 4)))
        e0 = A * h0 / vm - 1
        e_end = A * 0.375 * h0 / vm - 1
        out[name] = dict(V_micro=vm, micrograins=nm, table13_micrograins=n_micro, h0=h0, e0=e0,
                         h_end=0.375 * h0, e_end=e_end, load_steps=(h0 - 0.375 * h0) / 0.16)
    return out


def fit(z, m):
    n = len(z)
    mx, my = sum(z) / n, sum(m) / n
    sxx = sum((a - mx) ** 2 for a in z)
    syy = sum((b - my) ** 2 for b in m)
    sxy = sum((a - mx) * (b - my) for a, b in zip(z, m))
    k = sxy / sxx
    r2 = sxy * sxy / (sxx * syy)
    return k, r2


def load(run):
    d = os.path.join(ROOT, run)
    with open(os.path.join(d, "records.csv")) as f:
        rows = list(csv.DictReader(f))
    start = json.load(open(os.path.join(d, "report", "summary.json")))["dilatancy_branch"]["end_record"]
    recs = []
    for r in rows[start:]:
        sz = float(r["sigma_z [Pa]"])
        if sz > 0:
            recs.append((sz, 0.5 * (float(r["sigma_x [Pa]"]) + float(r["sigma_y [Pa]"])),
                         float(r["void_ratio [-]"]), float(r["core_void_ratio [-]"]), int(float(r["load_step [-]"]))))
    return recs


def k0_until(recs, stop):
    sel = []
    for rec in recs:
        sel.append(rec)
        if stop(rec):
            break
    k, r2 = fit([s[0] for s in sel], [s[1] for s in sel])
    # block bootstrap over load steps (records within a load step are correlated): 95 % interval
    blocks = {}
    for rec in sel:
        blocks.setdefault(rec[4], []).append(rec)
    keys = sorted(blocks)
    rng = random.Random(1)
    ks = []
    for _ in range(BOOT):
        pick = [rec for _k in keys for rec in blocks[rng.choice(keys)]]
        ks.append(fit([q[0] for q in pick], [q[1] for q in pick])[0])
    ks.sort()
    lo, hi = ks[int(0.025 * BOOT)], ks[int(0.975 * BOOT) - 1]
    return dict(ci=(lo, hi), K0=k, r2=r2, records=len(sel), sigma_z_min_MPa=min(s[0] for s in sel) / 1e6, sigma_z_max_MPa=max(s[0] for s in sel) / 1e6,
                e_last=sel[-1][2], e_core_last=sel[-1][3], reached=stop(sel[-1]))


def main():
    rep = report_end_state()
    print("Report end state (Table 2 volumes, Table 13, 0.375 h0, 16 x 16 mm):")
    for name, r in rep.items():
        print(f"  {name}: V_micro = {r['V_micro']:.1f} mm^3 ({r['micrograins']} micrograins, Table 13 "
              f"{r['table13_micrograins']}), h0 = {r['h0']} mm -> e0 = {r['e0']:.3f}; "
              f"h_end = {r['h_end']:.3f} mm -> e_end = {r['e_end']:.3f}; {r['load_steps']:.1f} load steps of 0.16 mm")
    runs = [("dense_reference", "dense"), ("loose_reference", "loose"), ("loose_to_0355", "loose")]
    print("\nOur K0 ((sx+sy)/2 on sz, records after the dilatancy branch, sigma_z > 0):")
    print(f"  {'run':16s} {'range':34s} {'K0 [95% block bootstrap]':>22s} {'R2':>7s} {'recs':>5s} {'sz_min..max MPa':>18s} {'e_last':>7s} {'ecore':>6s}")
    for run, kind in runs:
        if not os.path.isdir(os.path.join(ROOT, run)):
            continue
        recs = load(run)
        e_end = rep[kind]["e_end"]
        cases = [(f"to e <= {e_end:.3f} (report end e)", lambda s, e=e_end: s[2] <= e),
                 ("to sigma_z >= 40.4 MPa (T15 pt 6)", lambda s: s[0] >= 40.4e6),
                 ("whole run", lambda s: False)]
        for label, stop in cases:
            f = k0_until(recs, stop)
            note = "" if f["reached"] or label == "whole run" else "  (not reached: whole run)"
            print(f"  {run:16s} {label:34s} {f['K0']:6.3f} [{f['ci'][0]:.3f}, {f['ci'][1]:.3f}] {f['r2']:7.4f} {f['records']:5d} "
                  f"{f['sigma_z_min_MPa']:8.2g}..{f['sigma_z_max_MPa']:<8.1f} {f['e_last']:7.3f} {f['e_core_last']:6.3f}{note}")


if __name__ == "__main__":
    main()
