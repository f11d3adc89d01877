#!/usr/bin/env python3
"""Markdown table of crushing-series results folders (written by `crushlab crush`).

    python3 scripts/crush_table.py results/crush_4mm_reference_n96 results/crush_3mm_reference_n40 ...

One row per folder, read from its summary.json and tests.csv: tests run, valid n, Weibull m,
sigma0 = F0/D^2, sigma_mean +- s/sqrt(n), R^2 of P_s and of the Weibull plot, mean strain at the
peak of the valid tests, wall time and particle-steps per second. Standard library only.
"""
import csv
import json
import os
import sys


def row(folder):
    s = json.load(open(os.path.join(folder, "summary.json")))
    tests = list(csv.DictReader(open(os.path.join(folder, "tests.csv"))))
    valid = [t for t in tests if t["valid"] == "1"]
    strain = sum(float(t["strain_at_peak"]) for t in valid) / max(len(valid), 1)
    w = s.get("weibull")
    p = s["performance"]
    cells = [s["case"], f"{1e3 * s['grain_diameter_m']:g}", str(s["tests"]), str(s["valid"])]
    if w:
        cells += [f"{w['m']:.2f}", f"{w['sigma0_Pa'] / 1e6:.2f}",
                  f"{w['sigma_mean_Pa'] / 1e6:.2f} ± {w['sigma_sem_Pa'] / 1e6:.2f}",
                  f"{w['r2_survival']:.3f}", f"{w['r2_weibull_plot']:.3f}"]
    else:
        cells += ["–"] * 5
    cells += [f"{100 * strain:.1f}%", f"{p['wall_time_s'] / 60:.1f} min", f"{p['particle_steps_per_s'] / 1e6:.2f} M"]
    return "| " + " | ".join(cells) + " |"


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    print("| series | D [mm] | tests | valid n | m | σ0 [MPa] | σ_mean ± s/√n [MPa] | R² P_s | R² Weibull plot "
          "| mean strain at peak | wall time (2 workers) | particle-steps/s |")
    print("|---" * 12 + "|")
    for folder in argv[1:]:
        try:
            print(row(folder))
        except (OSError, KeyError, ValueError) as e:
            sys.exit(f"{folder}: not a complete crushing-series results folder ({e})")


if __name__ == "__main__":
    main(sys.argv)
