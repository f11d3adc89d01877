#!/usr/bin/env python3
"""Table 2 of the report against the committed grains (issue 29, item 5).

    python3 scripts/table2_grains.py

1. For every Table 2 row: the volume-equivalent micrograin diameter the row implies,
   d_eq = (6 V / (pi N))^(1/3), against that of its stated distribution (uniform in d over
   [d_min, d_max]: d_eq = ((d_max^4 - d_min^4) / (4 (d_max - d_min)))^(1/3)), and against the
   committed grain (cases/grains/*.txt.json).
2. Trim rules applied to the committed 4 mm normal grain (centre-trimmed, so it holds every ball
   with its centre within 2 mm): sub-spheres of D = 2 and 3 mm (20 random centres within the
   grain, 1 for 3.5 mm), trimmed by centre, inside, and inside a sphere enlarged by the mean
   micrograin radius (a reading that keeps the centre-trim count with the inside-trim size bias).
Standard library only.
"""
import json, math, os, random

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "cases", "grains")
# report Table 2: (row, grain file, D, d_min, d_max, N, V [mm^3], contacts, bonds, e_core)
T2 = [("2 mm normal", "grain_2mm_normal", 2, 0.4, 0.6, 48, 2.584, 169, 84, 0.588),
      ("3 mm normal", "grain_3mm_normal", 3, 0.4, 0.6, 155, 8.807, 691, 341, 0.581),
      ("4 mm normal", "grain_4mm_normal", 4, 0.4, 0.6, 365, 21.707, 1782, 881, 0.556),
      ("2 mm 4x", "grain_2mm_4x", 2, 0.252, 0.378, 120, 1.631, 523, 252, 0.611),
      ("3 mm 4x", "grain_3mm_4x", 3, 0.252, 0.378, 468, 7.032, 2237, 1136, 0.553),
      ("4 mm 4x", "grain_4mm_4x", 4, 0.252, 0.378, 1183, 18.142, 6261, 3040, 0.555),
      ("4 mm 2x", "grain_4mm_2x", 4, 0.317, 0.476, 553, 16.878, 2796, 1358, 0.554),
      ("4 mm 1:1", "grain_4mm_ratio_1to1", 4, 0.5, 0.5, 283, 16.706, 1086, 651, 0.596),
      ("4 mm 3:1", "grain_4mm_ratio_3to1", 4, 0.27, 0.75, 281, 16.202, 1023, 636, 0.529)]


def deq(V, N):
    return (6 * V / (math.pi * N)) ** (1 / 3)


def nominal(a, b):
    return a if a == b else ((b ** 4 - a ** 4) / (4 * (b - a))) ** (1 / 3)


def part1():
    print("row          | report N, V, bonds, 2B/N | report d_eq / nominal | ours: trim, N, V, bonds, 2B/N | dN dV dB | our d_eq / nominal")
    for row, f, D, a, b, N, V, C, B, e in T2:
        j = json.load(open(os.path.join(HERE, f + ".txt.json")))
        n, v, nb = j["micrograins"], j["micrograin_volume_m3"] * 1e9, j["bonds"]
        dn = nominal(a, b)
        print(f"{row:12s} | {N:5d} {V:7.3f} {B:5d} {2*B/N:4.2f} (contacts/bonds {C/B:4.2f}) | {deq(V, N):.4f} / {dn:.4f} = {deq(V, N)/dn:.3f} | "
              f"{j['trim']:6s} {n:5d} {v:7.3f} {nb:5d} {2*nb/n:4.2f} | {100*(n/N-1):+5.1f} {100*(v/V-1):+5.1f} {100*(nb/B-1):+5.1f} % | "
              f"{deq(v, n):.4f} / {dn:.4f} = {deq(v, n)/dn:.3f}")


def load(path):
    balls, bonds = [], []
    for line in open(path):
        if line.startswith("ball"):
            _, x, y, z, r = line.split()
            balls.append(tuple(float(t) * 1e3 for t in (x, y, z, r)))
        elif line.startswith("bond"):
            t = line.split()
            bonds.append((int(t[1]), int(t[2])))
    return balls, bonds


def trim(balls, bonds, c, R, rule, rbar):
    keep = set()
    for i, (x, y, z, r) in enumerate(balls):
        d = math.dist((x, y, z), c)
        if (rule == "centre" and d < R) or (rule == "inside" and d + r < R) or (rule == "inside+rbar" and d + r < R + rbar):
            keep.add(i)
    V = sum(4 / 3 * math.pi * balls[i][3] ** 3 for i in keep)
    return len(keep), V, sum(1 for a, b in bonds if a in keep and b in keep)


def part2():
    balls, bonds = load(os.path.join(HERE, "grain_4mm_normal.txt"))
    rbar = 0.25
    print("\nsub-spheres of the committed 4 mm grain (mean +- sd over the centres):")
    for D, maxoff, n in ((2.0, 0.6, 20), (3.0, 0.2, 20), (3.5, 0.0, 1)):
        random.seed(1)
        cs = [(0.0, 0.0, 0.0)]
        while len(cs) < n:
            v = [random.uniform(-maxoff, maxoff) for _ in range(3)]
            if math.hypot(*v) <= maxoff:
                cs.append(tuple(v))
        for rule in ("centre", "inside", "inside+rbar"):
            res = [trim(balls, bonds, c, D / 2, rule, rbar) for c in cs]
            m = [sum(r[k] for r in res) / len(res) for k in range(3)]
            sd = [(sum((r[k] - m[k]) ** 2 for r in res) / max(1, len(res) - 1)) ** 0.5 for k in range(3)]
            print(f"  D = {D} mm {rule:12s} N = {m[0]:6.1f} +- {sd[0]:4.1f}  V = {m[1]:6.3f} +- {sd[1]:5.3f}  "
                  f"bonds = {m[2]:6.1f} +- {sd[2]:4.1f}  d_eq = {deq(m[1], m[0]):.4f}")


if __name__ == "__main__":
    part1()
    part2()
