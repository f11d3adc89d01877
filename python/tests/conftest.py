"""Fixtures of the Python package's tests (ctest python.pytest sets PYTHONPATH, CRUSHLAB_BINARY and
CRUSHLAB_SOURCE_DIR). The tiny crushing series: tests/cases_crush/short_2mm.toml (a 43-micrograin
grain), 3 tests to 1.5 % strain at a ten times faster platen — about 2 s of one core."""
import os
import subprocess

import pytest

SOURCE = os.environ.get("CRUSHLAB_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "../..")))
BINARY = os.environ.get("CRUSHLAB_BINARY", os.path.join(SOURCE, "build/bin/crushlab"))
TINY = os.path.join(SOURCE, "tests/cases_crush/short_2mm.toml")
TINY_SET = [("compression.platen_velocity", 0.05), ("compression.max_strain", 0.015)]


def cli(*args):
    """The CLI's run: (exit code, stdout, stderr)."""
    r = subprocess.run([BINARY] + [str(a) for a in args], capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr


def cli_error(*args):
    """The CLI's message of bad input (stderr without "error: "), asserting exit code 1."""
    rc, _, err = cli(*args)
    assert rc == 1, err
    assert err.startswith("error: "), err
    return err.strip()[len("error: "):]


def tiny_case():
    import crushlab
    case = crushlab.Case.load(TINY)
    for k, v in TINY_SET:
        case.set(k, v)
    return case


@pytest.fixture(scope="session")
def tiny_series(tmp_path_factory):
    """The tiny series run in-process once, with the progress events it reported."""
    import crushlab
    case = tiny_case()
    events = []
    out = tmp_path_factory.mktemp("inproc") / "short_2mm"
    r = crushlab.crush(case, workers=1, output=out, quiet=True, progress=events.append)
    return r, events


@pytest.fixture(scope="session")
def tiny_series_cli(tmp_path_factory):
    """The same series run by the CLI (the reference of "the same results folders")."""
    out = tmp_path_factory.mktemp("cli") / "short_2mm"
    args = ["crush", TINY, "--workers", "1", "--output", out, "--quiet"]
    for k, v in TINY_SET:
        args += ["--set", f"{k}={v!r}"]
    rc, _, err = cli(*args)
    assert rc == 0, err
    return str(out)
