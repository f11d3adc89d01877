"""In-process runs: the same results folder as the CLI's, progress events, the results reader on
it, KeyboardInterrupt as a resumable stop, a study."""
import csv
import os
import signal
import threading

import numpy as np
import pytest

import crushlab
from conftest import TINY, cli, tiny_case


def csv_rows(path, drop=("wall_time_s",)):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return [{k: v for k, v in r.items() if k not in drop} for r in rows]


def test_in_process_series_writes_what_the_cli_writes(tiny_series, tiny_series_cli):
    r, _ = tiny_series
    assert isinstance(r, crushlab.results.CrushSeries)
    assert sorted(os.listdir(r.folder)) == sorted(os.listdir(tiny_series_cli))
    # bit-identical per-test numbers (the wall time is the one column that may differ)
    assert csv_rows(r.path("tests.csv")) == csv_rows(os.path.join(tiny_series_cli, "tests.csv"))
    cli_run = crushlab.results.open(tiny_series_cli)
    assert r.case == cli_run.case  # the case as run, with the overrides, recorded the same way
    assert "compression.platen_velocity=0.05" in r.case
    assert r.summary["build"] == cli_run.summary["build"]
    for i, c in r.curves().items():  # and the records of every test
        for k, v in c.items():
            np.testing.assert_array_equal(v, cli_run.curve(i)[k], err_msg=f"test {i}: {k}")
    assert not os.path.exists(r.folder + ".checkpoint")  # removed once the results are complete


def test_progress_reports_every_test(tiny_series):
    r, events = tiny_series
    tests = [e for e in events if e["kind"] == "test"]
    n = len(r.tests)
    assert [e["done"] for e in tests] == list(range(1, n + 1))
    assert all(e["total"] == n for e in tests)
    assert all(e["text"].startswith(f"[{e['done']:3d}/{n}] test") for e in tests)
    assert len([e for e in events if e["kind"] == "checkpoint"]) == n  # each test checkpointed


def test_reader_on_the_run(tiny_series):
    r, _ = tiny_series
    t = r.tests
    assert t.units["peak_force_N"] == "N" and t.units["strength_Pa"] == "Pa"
    assert t["test"].tolist() == list(range(len(t)))
    d = r.diameter
    np.testing.assert_allclose(t["strength_Pa"], t["peak_force_N"] / d**2, rtol=2e-6)  # Jaeger, CSV rounding
    full = r.table_h5()
    np.testing.assert_allclose(full["peak_force"], t["peak_force_N"], rtol=1e-6)
    assert full.units["peak_force"] == "N"
    for i, c in r.curves().items():
        assert c.units["force_top"] == "N" and c.units["strain"] == "-"
        assert np.all(np.diff(c["strain"]) > 0)
        # the record is sampled, the peak is the exact per-step maximum: never below a sample
        assert c["force_top"].max() <= full["peak_force"][i] * (1 + 1e-12)
        assert c["force_top"].max() >= 0.9 * full["peak_force"][i]
    rec = r.curve(0).structured()
    assert rec.dtype.names[0] and len(rec) == len(r.curve(0)["strain"])


def test_keyboard_interrupt_stops_and_resume_completes(tmp_path, tiny_series):
    ref, _ = tiny_series
    case = tiny_case()
    out = tmp_path / "interrupted"
    fired = threading.Event()

    def ctrl_c_after_first_test(e):
        if e["kind"] == "test" and not fired.is_set():
            fired.set()
            os.kill(os.getpid(), signal.SIGINT)  # what Ctrl-C sends

    with pytest.raises(KeyboardInterrupt):
        crushlab.crush(case, workers=1, output=out, quiet=True, progress=ctrl_c_after_first_test)
    ck = str(out) + ".checkpoint"
    assert not os.path.exists(out)  # nothing half-written
    finished = sorted(f for f in os.listdir(ck) if f.endswith(".bin"))
    assert 1 <= len(finished) < len(ref.tests)
    # resumed, the series is the uninterrupted one
    r = crushlab.crush(case, workers=1, output=out, quiet=True, resume=True)
    assert csv_rows(r.path("tests.csv")) == csv_rows(ref.path("tests.csv"))
    assert not os.path.exists(ck)


def test_a_raising_callback_stops_the_run_with_its_exception(tmp_path):
    def boom(e):
        raise RuntimeError("callback says no")

    with pytest.raises(RuntimeError, match="callback says no"):
        crushlab.crush(tiny_case(), tests=2, workers=1, output=tmp_path / "cb", quiet=True, progress=boom)
    assert os.path.isdir(str(tmp_path / "cb") + ".checkpoint")  # the first test is kept
    assert not os.path.exists(tmp_path / "cb")


def test_study_in_process(tmp_path):
    study = tmp_path / "study.toml"
    study.write_text(f'''name = "tiny_study"
base = "{TINY}"
set = {{ "series.tests" = 2, "compression.platen_velocity" = 0.05, "compression.max_strain" = 0.015 }}
[sweep]
values = {{ "bond.tensile_strength" = [300e6, 465e6] }}
''')
    events = []
    try:
        s = crushlab.study(study, jobs=2, output=tmp_path / "study_out", quiet=True, progress=events.append)
    except crushlab.CaseError as e:  # the study keys changed: show the CLI's view
        rc, out, err = cli("check", study)
        pytest.fail(f"{e}\nCLI: {err}")
    assert isinstance(s, crushlab.results.Study)
    assert len(s.table) == 2
    assert sorted(e["done"] for e in events if e["kind"] == "variant") == [1, 2]
    for label in s.variants:
        v = s.variant(label)
        assert isinstance(v, crushlab.results.CrushSeries) and len(v.tests) == 2
