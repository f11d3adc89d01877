"""crushlab.bridge runs crushlab-bridge (the FEM is linked there, not in the Python module): the
same results as the CLI's, its errors raised with the CLI's messages."""
import csv
import os
import signal
import threading
import time

import h5py
import numpy as np
import pytest

import crushlab
from conftest import cli, cli_error

D, F, R_CAP = 3e-3, 100.0, 0.25e-3


def synthetic_series(folder, tests=1):
    """A crushing-series folder with `tests` valid tests: two diametral platen contacts of F
    (test i: F (1 + i / 10))."""
    os.makedirs(folder)
    with open(os.path.join(folder, "summary.json"), "w") as f:
        f.write('{"name": "synthetic", "grain_diameter_m": %r}\n' % D)
    z = D / 2 - R_CAP
    forces = [F * (1 + i / 10) for i in range(tests)]
    with h5py.File(os.path.join(folder, "results.h5"), "w") as h5:
        h5["/table/valid"] = [1.0] * tests
        h5["/table/peak_force"] = forces
        h5["/table/index"] = np.arange(tests, dtype=np.int64)
        for i, f in enumerate(forces):
            g = h5.create_group(f"/tests/test_{i:04d}/platen_contacts/peak")
            g["wall"] = np.array([0, 1], dtype=np.int64)
            pts = np.array([[0, 0, -z], [0, 0, z]])
            g["centre"] = pts
            g["point"] = pts
            g["force"] = np.array([[0, 0, f], [0, 0, -f]])
            g["radius"] = [R_CAP, R_CAP]
            g.attrs["force_top_N"] = f
            g.attrs["strain"] = 0.01


def bridge_case(tmp_path, results="series", refinements=1):
    case = tmp_path / "bridge.toml"
    case.write_text(f'[dem]\nresults = "{results}"\n[material]\nyoung_modulus = 30e9\npoisson_ratio = 0.2\n'
                    f"[fem]\nfe_degree = 2\nglobal_refinements = {refinements}\nlocal_refinements = 0\n")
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


def test_ctrl_c_stops_crushlab_bridge_and_resume_finishes_it(tmp_path):
    synthetic_series(str(tmp_path / "series"), tests=3)
    case = bridge_case(tmp_path)  # each solve ~1.5 s: the stop lands during the second
    out = tmp_path / "py"
    first = tmp_path / "py.checkpoint" / "fem" / "test_0000" / "result.bin"

    def ctrl_c_after_the_first_solve():
        for _ in range(3000):
            if first.exists():
                os.kill(os.getpid(), signal.SIGINT)  # what Ctrl-C sends this process (not the child)
                return
            time.sleep(0.05)

    t = threading.Thread(target=ctrl_c_after_the_first_solve, daemon=True)
    t.start()
    with pytest.raises(KeyboardInterrupt):
        crushlab.bridge(str(case), output=str(out), quiet=True)
    t.join()
    assert not out.exists()  # nothing half-written
    assert first.exists()    # the solved test is kept
    r = crushlab.bridge(str(case), output=str(out), quiet=True, resume=True)
    rc, _, err = cli("bridge", case, "--output", tmp_path / "cli", "--quiet")
    assert rc == 0, err
    assert rows(r.path("tests.csv")) == rows(tmp_path / "cli" / "tests.csv")  # as a straight run
