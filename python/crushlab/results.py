"""Results folders as NumPy arrays, in pure Python (h5py, numpy; no C++).

    r = crushlab.results.open("results/crush_default")
    r.tests["peak_force_N"]          # one value per test, r.tests.units["peak_force_N"] == "N"
    r.weibull                        # summary.json's fit; r.fit_weibull() recomputes it
    r.curve(0)["force_top"]          # force-strain record of test 0 (results.h5)

open() tells the protocol from the files: a crushing series (tests.csv + a Weibull summary,
results.h5 when present), an oedometer test (records.h5 / records.csv, snapshots/), a virtual
material test (calibrate: records + "test" in summary.json), a bridge report, a study; anything
else is a Results with its summary.json and CSV tables. Tables are Table objects: a dict of
column name -> 1-D array with .units (column -> unit, "-" dimensionless) and .structured().
Layouts: the writers in dem/crush/crush_series.cpp, dem/oedometer/oedometer_run.cpp,
dem/calibration/calibration_run.cpp, bridge/bridge_run.cpp; docs/crush_results.md, docs/oedometer.md.
"""
import csv
import glob
import json
import os
import re

import numpy as np

__all__ = ["open", "Table", "Results", "CrushSeries", "Oedometer", "Calibration", "Bridge", "Study",
           "weibull_fit", "weibull_bootstrap"]

_builtin_open = open

# unit suffixes of the column names of tests.csv and the bridge's tables (peak_force_N, strength_Pa)
_SUFFIX_UNITS = {"N": "N", "Pa": "Pa", "rad": "rad", "s": "s", "m": "m", "J": "J", "MPa": "MPa", "mm": "mm"}


class Table(dict):
    """Columns of equal length: name -> 1-D NumPy array; .units: name -> unit ("" when not known)."""

    def __init__(self, columns=(), units=None):
        super().__init__(columns)
        self.units = dict(units or {})

    def __len__(self):  # the number of rows
        return len(next(iter(self.values()))) if dict.__len__(self) else 0

    @property
    def columns(self):
        return list(self.keys())

    def rows(self, mask):
        """The rows where the boolean array `mask` holds, as a Table."""
        return Table({k: v[mask] for k, v in self.items()}, self.units)

    def structured(self):
        """One NumPy structured array (a record per row)."""
        dtype = [(k, v.dtype) for k, v in self.items()]
        out = np.empty(len(self), dtype=dtype)
        for k, v in self.items():
            out[k] = v
        return out

    def __repr__(self):
        cols = ", ".join(f"{k} [{self.units.get(k) or '?'}]" for k in self.keys())
        return f"Table({len(self)} rows: {cols})"


def _column(values):
    """Integers as int64 (uint64 above its range: the test seeds), other numbers as float64,
    else strings."""
    integral = all(re.fullmatch(r"[+-]?\d+", v) for v in values)
    for kind in ((np.int64, np.uint64) if integral else ()) + (np.float64,):
        try:
            return np.array([int(v) for v in values] if integral else values, dtype=kind)
        except (ValueError, OverflowError):
            pass
    return np.array(values, dtype=str)


def read_csv(path):
    """A CSV file of ours as a Table: "name [unit]" headers (records.csv) or unit suffixes
    (peak_force_N); quoted text fields (tests.csv's reason) stay strings."""
    with _builtin_open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        return Table()
    header, body = rows[0], [r for r in rows[1:] if r]
    t = Table()
    for k, h in enumerate(header):
        m = re.fullmatch(r"(.*?) \[(.*)\]", h)
        name, unit = (m.group(1), m.group(2)) if m else (h, "")
        t[name] = _column([r[k] if k < len(r) else "" for r in body])
        if not m:  # a unit suffix (peak_force_N); a number without one is dimensionless
            suffix = name.rsplit("_", 1)[-1] if "_" in name else ""
            unit = _SUFFIX_UNITS.get(suffix, "" if t[name].dtype.kind == "U" else "-")
        t.units[name] = unit
    return t


def _h5_group(group):
    """The datasets directly in an h5py group as a Table (units from their "unit" attributes)."""
    t = Table()
    for name, ds in group.items():
        if hasattr(ds, "shape"):
            t[name] = ds[()]
            unit = ds.attrs.get("unit", "")
            t.units[name] = unit.decode() if isinstance(unit, bytes) else str(unit)
    return t


def _h5_tree(group, prefix=""):
    """Every dataset below an h5py group: "sub/name" -> array, with units."""
    t = Table()
    for name, item in group.items():
        if hasattr(item, "shape"):
            t[prefix + name] = item[()]
            unit = item.attrs.get("unit", "")
            t.units[prefix + name] = unit.decode() if isinstance(unit, bytes) else str(unit)
        else:
            sub = _h5_tree(item, prefix + name + "/")
            t.update(sub)
            t.units.update(sub.units)
    return t


def _attr_value(v):
    """An HDF5 attribute as Python: numbers as float / int (files before 2026-12-25 stored them as
    strings with 6 decimals: a string that is a number is read as one), text as str."""
    if isinstance(v, bytes):
        v = v.decode()
    if isinstance(v, str):
        return float(v) if re.fullmatch(r"\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*", v) else v
    return v.item() if hasattr(v, "item") else v


def _attr_dict(attrs):
    return {k: _attr_value(v) for k, v in attrs.items()}


def _h5_attrs(path):
    import h5py
    with h5py.File(path, "r") as f:
        return _attr_dict(f.attrs)


def _json(path):
    with _builtin_open(path, encoding="utf-8") as f:
        return json.load(f)


# --- Weibull statistics (the same estimator as dem/analysis/weibull.cpp) ---------------------------
def weibull_fit(forces, diameter=1.0):
    """McDowell's fit of peak forces [N] of grains of diameter d [m], as the C++ does: sort
    ascending, P_s(i) = 1 - i/(n+1), least squares of ln ln(1/P_s) on ln F. Returns a dict with
    m, F0_N, sigma0_Pa, r2_weibull_plot, sigma_mean_Pa, and the points (force, survival)."""
    F = np.sort(np.asarray(forces, dtype=float))
    n = len(F)
    if n < 2 or not np.all(np.isfinite(F)) or np.any(F <= 0) or F[0] == F[-1]:
        raise ValueError(f"Weibull fit: needs at least 2 positive, finite, not all equal forces, got {F}")
    ps = 1.0 - np.arange(1, n + 1) / (n + 1.0)
    x, y = np.log(F), np.log(-np.log(ps))
    dx, dy = x - x.mean(), y - y.mean()
    m = (dx * dy).sum() / (dx * dx).sum()
    c = y.mean() - m * x.mean()
    F0 = np.exp(-c / m)
    r2 = 1.0 - ((y - (m * x + c)) ** 2).sum() / (dy * dy).sum()
    s = F / diameter ** 2
    return {"n": n, "m": m, "F0_N": F0, "sigma0_Pa": F0 / diameter ** 2, "r2_weibull_plot": r2,
            "sigma_mean_Pa": s.mean(), "sigma_std_Pa": s.std(ddof=1), "force": F, "survival": ps,
            "diameter_m": diameter}


def weibull_bootstrap(forces, diameter=1.0, samples=2000, level=0.95, grid=None, seed=0, groups=None):
    """Percentile bootstrap of the Weibull fit: `samples` resamples (with replacement) of the
    forces, each fitted; returns the band of the fitted survival curve exp(-(F/F0)^m) on `grid`
    (forces [N]; default 200 points over the data's range widened by 30 %) and the intervals of
    m and sigma0: {"grid", "lower", "upper", "median", "m": (lo, hi), "sigma0_Pa": (lo, hi)}.
    groups: one label per force; then the groups are resampled, each with all its forces (a
    cluster bootstrap: the tests of one resting pose are near-replicates, not independent)."""
    F = np.asarray(forces, dtype=float)
    rng = np.random.default_rng(seed)
    if grid is None:
        grid = np.geomspace(F.min() / 1.3, F.max() * 1.3, 200)
    clusters = None
    if groups is not None:
        labels = list(groups)
        if len(labels) != len(F):
            raise ValueError(f"weibull_bootstrap: {len(labels)} group labels for {len(F)} forces")
        index = {}
        for i, g in enumerate(labels):
            index.setdefault(g, []).append(i)
        clusters = [np.array(v) for v in index.values()]
    curves, ms, s0 = [], [], []
    for _ in range(samples):
        if clusters is None:
            sample = rng.choice(F, size=len(F), replace=True)
        else:
            sample = F[np.concatenate([clusters[k] for k in rng.integers(0, len(clusters), len(clusters))])]
        if sample.min() == sample.max():
            continue  # no slope in this resample
        f = weibull_fit(sample, diameter)
        ms.append(f["m"])
        s0.append(f["sigma0_Pa"])
        curves.append(np.exp(-(grid / f["F0_N"]) ** f["m"]))
    curves = np.array(curves)
    a = (1.0 - level) / 2.0 * 100.0
    return {"grid": grid, "lower": np.percentile(curves, a, axis=0), "upper": np.percentile(curves, 100 - a, axis=0),
            "median": np.percentile(curves, 50, axis=0), "m": tuple(np.percentile(ms, [a, 100 - a])),
            "sigma0_Pa": tuple(np.percentile(s0, [a, 100 - a])), "samples": len(ms), "level": level}


# --- results folders ---------------------------------------------------------------------------------
class Results:
    """A results folder: .summary (summary.json), .tables (every *.csv as a Table), .case (the
    case text as run, from case.toml or the HDF5 attribute), .build (the build that wrote it)."""

    kind = "results"

    def __init__(self, folder):
        self.folder = os.path.abspath(os.fspath(folder))
        if not os.path.isdir(self.folder):
            raise FileNotFoundError(f"{self.folder}: no such results folder")
        p = self.path("summary.json")
        self.summary = _json(p) if os.path.exists(p) else {}
        self.build = self.summary.get("build", {})
        self._tables = None

    def path(self, *parts):
        return os.path.join(self.folder, *parts)

    def _records(self):
        """/records of records.h5 (full precision, units), else records.csv."""
        if os.path.exists(self.path("records.h5")):
            import h5py
            with h5py.File(self.path("records.h5"), "r") as f:
                return _h5_tree(f["records"])
        return self.tables["records"]

    @property
    def tests(self):
        """tests.csv (crushing series, bridge), one row per test."""
        return self.tables["tests"]

    @property
    def tables(self):
        if self._tables is None:
            self._tables = {os.path.splitext(os.path.basename(p))[0]: read_csv(p)
                            for p in sorted(glob.glob(self.path("*.csv")))}
        return self._tables

    @property
    def case(self):
        """The case text as run (with its overrides), or None."""
        p = self.path("case.toml")
        if os.path.exists(p):
            with _builtin_open(p, encoding="utf-8") as f:
                return f.read()
        for h5 in ("results.h5", "records.h5"):
            if os.path.exists(self.path(h5)):
                return _h5_attrs(self.path(h5)).get("crushlab_case")
        return None

    def __repr__(self):
        return f"{type(self).__name__}({self.folder!r})"


class CrushSeries(Results):
    """`crushlab crush`: .tests (tests.csv, one row per test), .weibull (summary.json's fit),
    .diameter [m]; with results.h5: .curve(i) (strain, force_top [N], broken ratios, energies
    [J] against strain) and .curves() of every test."""

    kind = "crush"

    @property
    def weibull(self):
        return self.summary.get("weibull")

    @property
    def diameter(self):
        return float(self.summary["grain_diameter_m"])

    @property
    def valid(self):
        """Boolean mask of the valid tests (the judgement of dem/crush/crush_validity)."""
        return self.tests["valid"].astype(int) == 1

    def valid_forces(self):
        """Peak forces [N] of the valid tests (what the Weibull fit uses)."""
        return self.tests["peak_force_N"][self.valid].astype(float)

    def fit_weibull(self):
        return weibull_fit(self.valid_forces(), self.diameter)

    def resting_poses(self):
        """Per valid test, its resting pose after the drop: (beta, gamma) of tests.csv rounded to
        1e-3 rad. Tests in one pose differ only by a spin about the load (near-replicates): a series
        with the report's step-1 rotation rests in 13-20 poses for 96 tests (docs/study_results.md)."""
        b = self.tests["beta_rad"][self.valid].astype(float)
        g = self.tests["gamma_rad"][self.valid].astype(float)
        return [(round(x, 3), round(y, 3)) for x, y in zip(b, g)]

    def bootstrap(self, samples=2000, level=0.95, seed=0, grid=None, by="pose"):
        """by="pose" (default): resample the resting poses, each with its tests; by="test":
        resample the tests as if independent."""
        if by not in ("pose", "test"):
            raise ValueError(f'CrushSeries.bootstrap: by must be "pose" or "test", not {by!r}')
        groups = self.resting_poses() if by == "pose" else None
        return weibull_bootstrap(self.valid_forces(), self.diameter, samples, level, grid, seed, groups)

    @property
    def has_curves(self):
        return os.path.exists(self.path("results.h5"))

    def curve(self, test):
        """The record of one test (index as in tests.csv) from results.h5: a Table of the series
        sampled against strain (strain, displacement [m], time [s], force_top [N], force_bottom,
        broken_ratio*, energy/* [J]); .fragment_sizes (micrograins per fragment, descending),
        .platen_contacts ({"peak": Table, "half_peak": Table}: wall, centre, point, force,
        radius) and .attrs (the judgement's reason) beside it."""
        import h5py
        if not self.has_curves:
            raise FileNotFoundError(f"{self.path('results.h5')}: not in this folder (committed runs keep tests.csv only)")
        with h5py.File(self.path("results.h5"), "r") as f:
            g = f[f"tests/test_{int(test):04d}"]
            everything = _h5_tree(g)
            attrs = _attr_dict(g.attrs)
            contacts = {name: _h5_group(g["platen_contacts"][name]) for name in g["platen_contacts"]} \
                if "platen_contacts" in g else {}
        n = len(everything["strain"])
        t = Table({k: v for k, v in everything.items() if not k.startswith("platen_contacts/")
                   and not k.startswith("bonds/") and k != "fragment_sizes" and len(v) == n}, everything.units)
        t.fragment_sizes = everything.get("fragment_sizes")
        # per bond (grain-file order), in series written since 2026-12-25: break_strain (-1 broken by
        # the release, NaN intact), platen_distance (midpoint from the nearer platen / D)
        t.bonds = {k[len("bonds/"):]: v for k, v in everything.items() if k.startswith("bonds/")}
        t.platen_contacts = contacts
        t.attrs = attrs
        return t

    def curves(self):
        """{test index: Table} of every test in results.h5."""
        import h5py
        with h5py.File(self.path("results.h5"), "r") as f:
            names = sorted(f["tests"].keys())
        return {int(n.split("_")[1]): self.curve(int(n.split("_")[1])) for n in names}

    def table_h5(self):
        """results.h5's per-test /table (full precision; tests.csv rounds to 7 digits)."""
        import h5py
        with h5py.File(self.path("results.h5"), "r") as f:
            return _h5_group(f["table"])


class Oedometer(Results):
    """`crushlab oedometer`: .records (one row per record: time [s], height [m], sigma_z [Pa],
    void_ratio, broken ratios, energies ...; records.h5, else records.csv), .load_steps (per load
    step, records.h5), .snapshots (the load steps with a snapshot) and .snapshot(k) (particles,
    bonds, contacts of load step k), .report (report/summary.json of oedometer-report, if any)."""

    kind = "oedometer"

    @property
    def records(self):
        return self._records()

    @property
    def load_steps(self):
        import h5py
        with h5py.File(self.path("records.h5"), "r") as f:
            return _h5_group(f["load_steps"])

    @property
    def snapshots(self):
        return sorted(int(m.group(1)) for p in glob.glob(self.path("snapshots", "step_*.h5"))
                      if (m := re.search(r"step_(\d+)\.h5$", p)))

    def snapshot(self, step):
        """{"particles": Table, "bonds": Table, "contacts": Table, "attrs": {...}} of load step `step`."""
        import h5py
        path = self.path("snapshots", f"step_{int(step):04d}.h5")
        with h5py.File(path, "r") as f:
            out = {g: _h5_group(f[g]) for g in f.keys() if not hasattr(f[g], "shape")}
            out["attrs"] = _attr_dict(f.attrs)
        return out

    @property
    def report(self):
        p = self.path("report", "summary.json")
        return _json(p) if os.path.exists(p) else None


class Calibration(Results):
    """`crushlab calibrate`: .records (records.h5 / records.csv) and .summary (E, nu, strength)."""

    kind = "calibration"

    @property
    def records(self):
        return self._records()


class Bridge(Results):
    """`crushlab bridge`: .tests (tests.csv: per test c, Jaeger and FEM strengths, F_pred),
    .stress_profile (stress_profile.csv, when written), .summary."""

    kind = "bridge"

    @property
    def stress_profile(self):
        return self.tables.get("stress_profile")


class Study(Results):
    """`crushlab study`: .table (study.csv: a row per variant), .variant(label) (its results)."""

    kind = "study"

    @property
    def table(self):
        return self.tables["study"]

    @property
    def variants(self):
        return sorted(os.path.basename(p) for p in glob.glob(self.path("variants", "*")) if os.path.isdir(p)
                      and not re.search(r"\.(checkpoint|partial-\d+)$", p))

    def variant(self, label):
        return open(self.path("variants", label))


def open(folder):  # noqa: A001 - crushlab.results.open, as the issue names it
    """The results folder `folder` as the reader of its protocol (see the module's doc)."""
    folder = os.fspath(folder)
    has = lambda *p: os.path.exists(os.path.join(folder, *p))  # noqa: E731
    summary = {}
    if has("summary.json"):
        try:
            summary = _json(os.path.join(folder, "summary.json"))
        except (ValueError, OSError):
            summary = {}
    if has("study.csv") or has("study.toml"):
        return Study(folder)
    if has("bridge_report.md"):
        return Bridge(folder)
    if has("tests.csv") and ("weibull" in summary or "series_seed" in summary or has("results.h5")):
        return CrushSeries(folder)
    if summary.get("test") in ("uniaxial", "brazilian", "tension") or (has("records.h5") and "test" in summary):
        return Calibration(folder)
    if has("records.h5") or has("records.csv"):
        return Oedometer(folder)
    return Results(folder)
