"""examples/triaxial.py on a tiny size: one 43-micrograin grain in six servo walls, 1 MPa isotropic,
then 3000 steps of shearing at 20 /s (axial strain ~0.1 %). Physics sanity, with stated tolerances."""
import csv
import os
import subprocess
import sys

from conftest import SOURCE

P = 1e6  # confining pressure [Pa]
TOL = 0.02  # the isotropic stage's convergence tolerance (the script's --tolerance)


def test_triaxial_example(tmp_path):
    out = tmp_path / "triaxial"
    r = subprocess.run([sys.executable, os.path.join(SOURCE, "examples/triaxial.py"), "--copies", "1",
                        "--pressure", str(P), "--tolerance", str(TOL), "--iso-steps", "20000",
                        "--shear-steps", "3000", "--out", str(out),
                        "--grain", os.path.join(SOURCE, "cases/grains/grain_2mm_normal.txt"),
                        "--case", os.path.join(SOURCE, "cases/crush/crush_2mm_reference.toml")],
                       capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg"))
    assert r.returncode == 0, r.stderr
    for ext in ("png", "pdf"):
        assert os.path.getsize(out / f"triaxial.{ext}") > 1000
    rows = list(csv.DictReader(open(out / "triaxial.csv")))
    iso = [{k: float(v) for k, v in row.items() if k != "stage"} for row in rows if row["stage"] == "isotropic"]
    dev = [{k: float(v) for k, v in row.items() if k != "stage"} for row in rows if row["stage"] == "deviatoric"]
    # the isotropic stage converged: all six wall stresses within TOL of P at its last record
    last = iso[-1]
    assert last["lateral_error"] < TOL
    assert abs(last["sigma_z"] / P - 1) < TOL and abs(last["q"]) < 2 * TOL * P
    assert len(dev) == 3000 // 50
    # shearing: the lateral walls keep the confining stress within 10 % at every record
    assert max(d["lateral_error"] for d in dev) < 0.10
    # q starts at ~0 (within 5 % of P over the first record) and rises: it ends above 0.2 P, and axial
    # strain grows monotonically from 0 at the imposed rate (top and bottom walls at constant speed)
    assert abs(dev[0]["q"]) < 0.05 * P
    assert dev[-1]["q"] > 0.2 * P
    ea = [d["axial_strain"] for d in dev]
    assert all(b > a for a, b in zip(ea, ea[1:]))
    rate = (ea[-1] - ea[0]) / (dev[-1]["time"] - dev[0]["time"])
    assert abs(rate / 20.0 - 1) < 1e-6  # walls at 10 /s x the initial height each: exact up to rounding
    assert all(0 <= d["broken_bonds"] <= 92 for d in dev)
