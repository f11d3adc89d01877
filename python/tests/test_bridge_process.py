"""crushlab.bridge runs crushlab-bridge (the FEM is linked there, not in the Python module): the
same results as the CLI's, its errors raised with the CLI's messages."""
import csv
import os

import h5py
import numpy as np
import pytest

import crushlab
from conftest import cli, cli_error

D, F, R_CAP = 3e-3, 100.0, 0.25e-3


def synthetic_series(folder):
    """A crushing-series folder with one valid test: two diametral platen contacts of F."""
    os.makedirs(folder)
    with open(os.path.join(folder, "summary.json"), "w") as f:
        f.write('{"name": "synthetic", "grain_diameter_m": %r}\n' % D)
    z = D / 2 - R_CAP
    with h5py.File(os.path.join(folder, "results.h5"), "w") as h5:
        h5["/table/valid"] = [1.0]
        h5["/table/peak_force"] = [F]
        h5["/table/index"] = np.array([0], dtype=np.int64)
        g = h5.create_group("/tests/test_0000/platen_contacts/peak")
        g["wall"] = np.array([0, 1], dtype=np.int64)
        pts = np.array([[0, 0, -z], [0, 0, z]])
        g["centre"] = pts
        g["point"] = pts
        g["force"] = np.array([[0, 0, F], [0, 0, -F]])
        g["radius"] = [R_CAP, R_CAP]
        g.attrs["force_top_N"] = F
        g.attrs["strain"] = 0.01


def bridge_case(tmp_path, results="series"):
    case = tmp_path / "bridge.toml"
    case.write_text(f'[dem]\nresults = "{results}"\n[material]\nyoung_modulus = 30e9\npoisson_ratio = 0.2\n'
                    "[fem]\nfe_degree = 2\nglobal_refinements = 1\nlocal_refinements = 0\n")
    return case


def rows(path):
    with open(path, newline="") as f:
        return [{k: v for k, v in r.items() if not k.endswith("seconds")} for r in csv.DictReader(f)]  # not timings


def test_bridge_from_python_is_the_cli_run(tmp_path):
    synthetic_series(str(tmp_path / "series"))
    case = bridge_case(tmp_path)
    r = crushlab.bridge(str(case), output=str(tmp_path / "py"), quiet=True)
    assert isinstance(r, crushlab.results.Bridge)
    assert os.path.samefile(r.folder, tmp_path / "py")
    rc, _, err = cli("bridge", case, "--output", tmp_path / "cli", "--quiet")
    assert rc == 0, err
    assert rows(r.path("tests.csv")) == rows(tmp_path / "cli" / "tests.csv")
    # sigma at the centre of a sphere between two diametral loads: 0.9 F / D^2 (Hiramatsu & Oka
    # 1966, nu ~ 0.2-0.3); the coarse mesh and the loads' caps of 1/6 D: within 10 %
    assert float(r.tests["c_centre"][0]) == pytest.approx(0.9, rel=0.10)


def test_bad_bridge_case_is_refused_in_process_with_the_cli_message(tmp_path):
    case = bridge_case(tmp_path)
    with pytest.raises(crushlab.CaseError) as e:
        crushlab.bridge(str(case), output=str(tmp_path / "out"), quiet=True)  # no series folder
    assert str(e.value) == cli_error("bridge", case, "--output", tmp_path / "out", "--quiet")
    assert not os.path.exists(tmp_path / "out")


def test_a_failure_in_crushlab_bridge_is_raised_with_its_message(tmp_path, capfd):
    # a series folder that passes the case check (results.h5 and summary.json exist) and fails in
    # crushlab-bridge, when the run reads it: its summary names no grain diameter
    os.makedirs(tmp_path / "series")
    (tmp_path / "series" / "summary.json").write_text('{"name": "empty"}\n')
    h5py.File(tmp_path / "series" / "results.h5", "w").close()
    case = bridge_case(tmp_path)
    rc, _, err = cli("bridge", case, "--output", tmp_path / "cli", "--quiet")
    assert rc == 1 and "grain_diameter_m" in err, err
    capfd.readouterr()
    with pytest.raises(crushlab.CaseError) as e:
        crushlab.bridge(str(case), output=str(tmp_path / "py"), quiet=True)
    assert err.strip() == "error: " + str(e.value)
    assert capfd.readouterr().err.strip() == err.strip()  # the child's stderr passed through
    assert not os.path.exists(tmp_path / "py")
