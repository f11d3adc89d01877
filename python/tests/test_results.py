"""The results readers and plots against committed folders (read-only) and the tiny run."""
import os

import numpy as np
import pytest

from crushlab import plots, results
from conftest import SOURCE

CRUSH = os.path.join(SOURCE, "docs/crush_runs/crush_4mm_reference_E194_n6")
OEDO = os.path.join(SOURCE, "docs/oedometer_runs/loose_to_0355")


def test_committed_crush_series_and_its_weibull_fit():
    s = results.open(CRUSH)
    assert isinstance(s, results.CrushSeries)
    assert len(s.tests) == s.summary["tests"]
    assert int(s.valid.sum()) == s.summary["valid"]
    assert s.tests["seed"].dtype.kind in "iu" and s.tests["reason"].dtype.kind == "U"
    # the Python fit (same estimator, written again) on tests.csv's 7-digit forces reproduces the C++ fit
    fit, ref = s.fit_weibull(), s.weibull
    assert fit["n"] == ref["n"]
    for k in ("m", "F0_N", "sigma0_Pa", "r2_weibull_plot", "sigma_mean_Pa", "sigma_std_Pa"):
        assert fit[k] == pytest.approx(ref[k], rel=1e-5), k


def test_weibull_fit_of_points_on_a_weibull_law():
    # forces placed exactly at the quantiles F_i = F0 (ln 1/P_s(i))^(1/m): the fit returns m and F0
    n, m, F0 = 30, 4.0, 200.0
    ps = 1 - np.arange(1, n + 1) / (n + 1)
    F = F0 * (-np.log(ps)) ** (1 / m)
    f = results.weibull_fit(F[::-1], diameter=0.002)
    assert f["m"] == pytest.approx(m, rel=1e-12)
    assert f["F0_N"] == pytest.approx(F0, rel=1e-12)
    assert f["sigma0_Pa"] == pytest.approx(F0 / 0.002**2, rel=1e-12)


def test_bootstrap_band_holds_the_fit():
    s = results.open(CRUSH)
    band = s.bootstrap(samples=300, seed=1)
    fit = s.fit_weibull()
    law = np.exp(-(band["grid"] / fit["F0_N"]) ** fit["m"])
    assert np.all(band["lower"] <= band["upper"])
    inside = (law >= band["lower"] - 1e-12) & (law <= band["upper"] + 1e-12)
    assert inside.mean() > 0.9
    assert band["m"][0] < fit["m"] < band["m"][1]


def test_pose_bootstrap_counts_replicates_once():
    # 20 strengths, each tested 5 times with the same result (the tests of one resting pose): resampling
    # the tests as if independent narrows the interval of m by about sqrt(5); resampling the groups gives
    # the spread of the 20 (widths within 30 % of the unreplicated data's, 1000 resamples each)
    n, m, F0 = 20, 4.0, 200.0
    ps = 1 - np.arange(1, n + 1) / (n + 1)
    F = F0 * (-np.log(ps)) ** (1 / m)
    rep, groups = np.repeat(F, 5), np.repeat(np.arange(n), 5)
    width = lambda b: b["m"][1] - b["m"][0]
    alone = width(results.weibull_bootstrap(F, samples=1000, seed=1))
    by_group = width(results.weibull_bootstrap(rep, samples=1000, seed=1, groups=groups))
    by_test = width(results.weibull_bootstrap(rep, samples=1000, seed=1))
    assert by_group == pytest.approx(alone, rel=0.3)
    assert by_test < 0.6 * alone
    with pytest.raises(ValueError, match="group labels"):
        results.weibull_bootstrap(F, groups=[0, 1])


def test_series_bootstrap_resamples_resting_poses():
    s = results.open(CRUSH)
    poses = s.resting_poses()
    assert len(poses) == int(s.valid.sum())
    assert s.bootstrap(samples=50, seed=1, by="test")["samples"] > 0
    with pytest.raises(ValueError, match="pose"):
        s.bootstrap(by="seed")


def test_committed_oedometer_records():
    t = results.open(OEDO)
    assert isinstance(t, results.Oedometer)
    r = t.records
    assert r.units["sigma_z"] == "Pa" and r.units["void_ratio"] == "-" and r.units["time"] == "s"
    assert len(r) == t.summary["records"]
    assert r["void_ratio"][-1] == pytest.approx(t.summary["final_void_ratio"], rel=1e-9)
    assert r["height"][0] == pytest.approx(t.summary["h0_m"], rel=1e-9)
    assert r["load_step"][-1] == t.summary["load_steps"]
    assert t.report["bauer"]["available"]


@pytest.mark.parametrize("fmt", ["pdf", "png", "svg"])
def test_plots_are_written(tmp_path, fmt, tiny_series):
    magic = {"pdf": b"%PDF", "png": b"\x89PNG", "svg": b"<?xml"}[fmt]
    files = plots.save(plots.weibull(CRUSH, bootstrap=200), tmp_path / "weibull", formats=(fmt,))
    files += plots.save(plots.compression(OEDO), tmp_path / f"compression.{fmt}")
    files += plots.save(plots.force_strain(tiny_series[0]), tmp_path / f"force_strain.{fmt}")
    for f in files:
        with open(f, "rb") as h:
            assert h.read(5).startswith(magic), f


def test_hdf5_attributes_are_numbers_whatever_the_file_s_age(tmp_path):
    """Files from 2026-12-25 on store numbers as HDF5 numbers; older ones as 6-decimal strings:
    both read as Python numbers, text as text."""
    import h5py
    from crushlab.results import _h5_attrs
    p = tmp_path / "a.h5"
    with h5py.File(p, "w") as f:
        f.attrs["time_s"] = 1.25e-5          # new: a number
        f.attrs["height_m"] = "0.024400"     # old: a number as a string
        f.attrs["step"] = "-3e2"
        f.attrs["reason"] = "valid"
        f.attrs["crushlab_case"] = b"name = \"x\"\n[grain]\n"
    a = _h5_attrs(str(p))
    assert a["time_s"] == 1.25e-5 and isinstance(a["time_s"], float)
    assert a["height_m"] == 0.0244 and a["step"] == -300.0
    assert a["reason"] == "valid" and a["crushlab_case"].startswith("name = ")
