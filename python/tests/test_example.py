"""examples/sweep_crush.py on a tiny size: three series of the 43-micrograin grain, 3 tests each
at a ten times faster platen, to 3 % strain (the 2x bond strength crushes at 1.5-2 %)."""
import os
import subprocess
import sys

from conftest import SOURCE, TINY


def test_sweep_example(tmp_path):
    out = tmp_path / "sweep"
    r = subprocess.run([sys.executable, os.path.join(SOURCE, "examples/sweep_crush.py"), TINY, "3", str(out),
                        "compression.platen_velocity=0.05", "compression.max_strain=0.03"],
                       capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg"))
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("bond strength ") == 3
    for ext in ("pdf", "png"):
        assert os.path.getsize(out / f"sigma0_vs_bond_strength.{ext}") > 1000
    for s in ("2.325e+08", "4.65e+08", "9.3e+08"):
        assert os.path.exists(out / f"strength_{s}" / "tests.csv")
