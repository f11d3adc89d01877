"""A parameter sweep of a crushing series from Python: the Weibull sigma0 against the bond strength.
    PYTHONPATH=build/python /usr/bin/python3 examples/sweep_crush.py [case] [tests] [output] [key=value ...]"""
import sys
import tomllib

import crushlab
from crushlab import plots

case_file = sys.argv[1] if len(sys.argv) > 1 else "cases/crush/crush_2mm_reference.toml"
tests = int(sys.argv[2]) if len(sys.argv) > 2 else 24
out = sys.argv[3] if len(sys.argv) > 3 else "results/sweep_bond_strength"
extra = [a.split("=", 1) for a in sys.argv[4:]]  # further overrides, e.g. compression.max_strain=0.015
strengths = [232.5e6, 465e6, 930e6]  # bond.tensile_strength [Pa]: the report's 0.5x, 1x, 2x
series = []
for s in strengths:
    case = crushlab.Case.load(case_file).set("bond.tensile_strength", s)
    for key, text in extra:
        case.set(key, tomllib.loads(f"v = {text}")["v"])
    series.append(crushlab.crush(case, tests=tests, output=f"{out}/strength_{s:.4g}", overwrite=True, quiet=True,
                                 progress=lambda p: p["kind"] == "test" and print(p["text"], flush=True)))
    fit = series[-1].fit_weibull()
    print(f"bond strength {s / 1e6:g} MPa: m = {fit['m']:.2f}, sigma0 = {fit['sigma0_Pa'] / 1e6:.3g} MPa")
print("plots:", plots.save(plots.sweep(strengths, series, "bond tensile strength [Pa]"),
                           f"{out}/sigma0_vs_bond_strength", formats=("pdf", "png")))
