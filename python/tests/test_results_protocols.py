"""The results readers of the calibration and bridge folders (results.Calibration, results.Bridge)
against tiny runs made here: a 96-ball bonded lattice in uniaxial compression (about 0.2 s) and the
bridge of the tiny crushing series on the coarsest FEM mesh."""
import json
import math

import numpy as np
import pytest

import crushlab
from crushlab import results

LATTICE = """name = "lattice"
[specimen]
lattice = [4, 4, 6]
lattice_radius = 0.25e-3
[material]
young_modulus = 90e9
poisson_ratio = 0.08
density = 2650.0
friction = 0.55
[bond]
normal_stiffness = 4.75e14
tensile_strength = 465e6
[test]
kind = "uniaxial"
platen_velocity = 0.01
max_strain = 5e-4
record_interval = 50
modulus_window = [0.2, 1.0]
"""


def test_calibration_reader(tmp_path):
    case = tmp_path / "lattice.toml"
    case.write_text(LATTICE)
    r = crushlab.calibrate(case, output=tmp_path / "out", threads=1, quiet=True)
    assert isinstance(r, results.Calibration) and r.kind == "calibration"
    assert isinstance(results.open(tmp_path / "out"), results.Calibration)
    rec = r.records  # records.h5 at full precision
    assert rec.units["stress_axial"] == "Pa" and rec.units["time"] == "s" and rec.units["strain_platen"] == "-"
    assert len(rec) == r.summary["records"]
    csv = r.tables["records"]  # the same records as records.csv (7 digits)
    assert csv.units["stress_axial"] == "Pa" and len(csv) == len(rec)
    for k in ("time", "stress_axial", "strain_platen", "love_weber_zz"):
        assert np.allclose(csv[k], rec[k], rtol=1e-6, atol=1e-12 * np.abs(rec[k]).max()), k
    # E of the lattice by hand (each column of bonds a spring k_n A per spacing s), as the C++ test
    s, A = 2 * 0.25e-3 * (1 + 1e-3), math.pi * (0.5 * 0.25e-3) ** 2
    E_hand = 4.75e14 * A / s
    assert r.summary["young_modulus_Pa"] == pytest.approx(E_hand, rel=0.01)
    # the peak of the records is the summary's, and the platen stress is the Love-Weber stress of the block
    assert np.abs(rec["force_top"]).max() == pytest.approx(r.summary["peak_force_N"], rel=1e-9)
    assert -rec["love_weber_zz"][-1] / rec["stress_axial"][-1] == pytest.approx(1.0, abs=0.03)
    assert r.summary["test"] == "uniaxial" and r.build["version"] == crushlab.__version__
    assert r.summary["case_file"].endswith("lattice.toml")  # (the calibration folder keeps no case text: r.case is None)


def test_bridge_reader(tmp_path, tiny_series):
    series = tiny_series[0]
    case = tmp_path / "bridge.toml"
    case.write_text(f'[dem]\nresults = "{series.folder}"\n[material]\nyoung_modulus = 30e9\npoisson_ratio = 0.2\n'
                    '[fem]\nfe_degree = 1\nglobal_refinements = 0\nlocal_refinements = 0\n')
    r = crushlab.bridge(case, output=tmp_path / "bridge", quiet=True)
    assert isinstance(r, results.Bridge) and r.kind == "bridge"
    t = r.tests
    assert len(t) == int(series.valid.sum()) == len(r.summary["tests"])
    assert t.units["peak_force_N"] == "N" and t.units["jaeger_Pa"] == "Pa" and t.units["c_centre"] == "-"
    # the table and summary.json agree test by test, and the tests are the series' valid ones
    for k, entry in enumerate(r.summary["tests"]):
        assert t["test"][k] == entry["test"]
        assert t["c_centre"][k] == pytest.approx(entry["c_centre"], rel=1e-5)
        assert t["force_top_N"][k] == pytest.approx(entry["force_top_N"], rel=1e-9)
    valid = np.flatnonzero(series.valid)
    assert list(t["test"]) == list(series.tests["index"][valid] if "index" in series.tests else valid)
    assert t["peak_force_N"] == pytest.approx(series.valid_forces(), rel=1e-6)
    # Jaeger's strength is F / D^2 of the recorded platen force
    assert t["jaeger_Pa"] == pytest.approx(t["force_top_N"] / series.diameter ** 2, rel=1e-5)
    assert r.stress_profile is None  # no [profile] asked for
    with open(r.path("summary.json")) as f:
        assert json.load(f) == r.summary
