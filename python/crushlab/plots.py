"""Figures of results folders with matplotlib, for papers: labelled axes with units, the fit and
its uncertainty, saved as PDF, PNG and/or SVG.

    from crushlab import results, plots
    s = results.open("results/crush_default")
    plots.save(plots.weibull(s), "weibull", formats=("pdf", "png", "svg"))
    plots.save(plots.force_strain(s), "force_strain.pdf")
    plots.save(plots.compression(results.open("results/oedometer_x")), "compression.svg")
"""
import os

import numpy as np

from . import results as _results

__all__ = ["weibull", "force_strain", "compression", "sweep", "save"]


def _pyplot():
    import matplotlib
    if not os.environ.get("DISPLAY") and "MPLBACKEND" not in os.environ:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save(fig, file, formats=None, dpi=300):
    """Saves `fig` as `file`; with formats=("pdf", "png", "svg") as file.<ext> for each. Returns the paths."""
    file = os.fspath(file)
    stem, ext = os.path.splitext(file)
    paths = [f"{stem}.{f.lstrip('.')}" for f in formats] if formats else [file if ext else file + ".pdf"]
    for p in paths:
        os.makedirs(os.path.dirname(os.path.abspath(p)), exist_ok=True)
        fig.savefig(p, dpi=dpi, bbox_inches="tight")
    return paths


def _series_list(series):
    if isinstance(series, (list, tuple)):
        return [_results.open(s) if not isinstance(s, _results.Results) else s for s in series]
    return [_results.open(series) if not isinstance(series, _results.Results) else series]


def weibull(series, bootstrap=2000, level=0.95, seed=0, labels=None):
    """Two panels of one or more crushing series: (a) survival probability against the Jaeger
    strength sigma = F/d^2 [MPa] — the tests (P_s = 1 - i/(n+1)), the fitted Weibull law and its
    percentile-bootstrap `level` band; (b) the Weibull plot ln ln(1/P_s) against ln(sigma/1 MPa)
    with the regression line; m and sigma0 with their bootstrap intervals in the legend."""
    plt = _pyplot()
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.2))
    for k, s in enumerate(_series_list(series)):
        d = s.diameter
        fit = s.fit_weibull()
        colour = f"C{k}"
        name = labels[k] if labels else s.summary.get("case", os.path.basename(s.folder))
        sig = fit["force"] / d**2 / 1e6
        a.plot(sig, fit["survival"], "o", color=colour, ms=4, label=f"{name}: tests (n = {fit['n']})")
        band = s.bootstrap(samples=bootstrap, level=level, seed=seed) if bootstrap else None
        grid = band["grid"] if band else np.geomspace(fit["force"].min() / 1.3, fit["force"].max() * 1.3, 200)
        law = np.exp(-(grid / fit["F0_N"]) ** fit["m"])
        text = f"m = {fit['m']:.2f}, $\\sigma_0$ = {fit['sigma0_Pa'] / 1e6:.3g} MPa"
        if band:
            text = (f"m = {fit['m']:.2f} [{band['m'][0]:.2f}, {band['m'][1]:.2f}], $\\sigma_0$ = "
                    f"{fit['sigma0_Pa'] / 1e6:.3g} [{band['sigma0_Pa'][0] / 1e6:.3g}, {band['sigma0_Pa'][1] / 1e6:.3g}] MPa")
            a.fill_between(grid / d**2 / 1e6, band["lower"], band["upper"], color=colour, alpha=0.2, lw=0,
                           label=f"bootstrap {level:.0%} band ({band['samples']} resamples)")
        a.plot(grid / d**2 / 1e6, law, "-", color=colour, label="Weibull fit: " + text)
        x = np.log(sig)
        b.plot(x, np.log(-np.log(fit["survival"])), "o", color=colour, ms=4)
        xl = np.linspace(x.min() - 0.2, x.max() + 0.2, 2)
        b.plot(xl, fit["m"] * (xl - np.log(fit["sigma0_Pa"] / 1e6)), "-", color=colour,
               label=f"{name}: m = {fit['m']:.2f}, $R^2$ = {fit['r2_weibull_plot']:.3f}")
    a.set_xlabel(r"strength $\sigma = F/d^2$ [MPa]")
    a.set_ylabel(r"survival probability $P_s$ [-]")
    a.set_ylim(-0.02, 1.02)
    a.legend(fontsize=7, loc="upper right")
    a.set_title("(a) survival probability")
    b.set_xlabel(r"$\ln(\sigma / 1\,\mathrm{MPa})$")
    b.set_ylabel(r"$\ln\ln(1/P_s)$")
    b.legend(fontsize=7, loc="upper left")
    b.set_title("(b) Weibull plot")
    fig.tight_layout()
    return fig


def force_strain(series, strain_points=400):
    """Force against axial strain of every test of a crushing series (results.h5): each test a
    thin line (valid ones coloured, the others grey), the envelope of all tests (min to max on a
    common strain grid, shaded) and their median; the peaks marked."""
    plt = _pyplot()
    s = _series_list(series)[0]
    curves = s.curves()
    valid = dict(zip(s.tests["test"].astype(int), s.valid))
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    top = max(float(c["strain"].max()) for c in curves.values() if len(c["strain"]))
    grid = np.linspace(0.0, top, strain_points)
    stack = []
    for i, c in sorted(curves.items()):
        if not len(c["strain"]):
            continue
        ok = valid.get(i, False)
        ax.plot(c["strain"] * 100, c["force_top"], lw=0.6, color="C0" if ok else "0.6", alpha=0.7)
        k = int(np.argmax(c["force_top"]))
        ax.plot(c["strain"][k] * 100, c["force_top"][k], "v", ms=3, color="C3" if ok else "0.5")
        f = np.interp(grid, c["strain"], c["force_top"], right=np.nan)
        stack.append(f)
    stack = np.array(stack)
    with np.errstate(all="ignore"):
        lo, hi, med = np.nanmin(stack, 0), np.nanmax(stack, 0), np.nanmedian(stack, 0)
    ax.fill_between(grid * 100, lo, hi, color="C0", alpha=0.15, lw=0, label=f"envelope of {len(stack)} tests")
    ax.plot(grid * 100, med, "k-", lw=1.5, label="median")
    ax.plot([], [], color="C0", lw=0.8, label="valid test")
    ax.plot([], [], color="0.6", lw=0.8, label="rejected test")
    ax.plot([], [], "v", color="C3", ms=3, lw=0, label="peak force")
    ax.set_xlabel("axial strain [%]")
    ax.set_ylabel("top platen force $F$ [N]")
    ax.set_title(f"{s.summary.get('case', '')}: d = {s.diameter * 1e3:.3g} mm, {len(stack)} tests")
    ax.set_xlim(0, top * 100)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def compression(test, bauer=True):
    """The oedometer's compression curve: void ratio e (and the core void ratio) against lg
    sigma_z, with the broken-bond ratio on the right axis; with bauer and a report
    (oedometer-report) holding a converged Bauer fit and K0: Bauer's law
    e = e0 exp(-(3p_s/h_s)^n) at 3p_s = (1 + 2 K0) sigma_z (report Eq. 11)."""
    plt = _pyplot()
    t = test if isinstance(test, _results.Results) else _results.open(test)
    r = t.records
    sz, e = np.asarray(r["sigma_z"], float), np.asarray(r["void_ratio"], float)
    keep = sz > 0
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.semilogx(sz[keep] / 1e3, e[keep], "-", color="C0", lw=1.2, label="void ratio $e$")
    if "core_void_ratio" in r:
        ax.semilogx(sz[keep] / 1e3, np.asarray(r["core_void_ratio"], float)[keep], "-", color="C2", lw=1.0,
                    label="core void ratio $e_{core}$")
    rep = t.report if bauer else None
    if rep and rep.get("bauer", {}).get("available") and rep.get("lateral_stresses", {}).get("available"):
        fit, k0 = rep["bauer"]["overall"], rep["lateral_stresses"]["K0"]
        lo = max(rep["bauer"].get("weight_stress_Pa", 0.0), rep.get("dilatancy_branch", {}).get("sigma_z_end_Pa", 0.0),
                 sz[keep].min())  # the range it was fitted on (oedometer_report.cpp)
        s = np.geomspace(lo, sz.max(), 200)
        ax.semilogx(s / 1e3, fit["e0"] * np.exp(-((1 + 2 * k0) * s / fit["hs_Pa"]) ** fit["n"]), "--", color="C3",
                    label=f"Bauer: $e_0$ = {fit['e0']:.3g}, $h_s$ = {fit['hs_Pa'] / 1e6:.3g} MPa, n = {fit['n']:.3g}")
    ax.set_xlabel(r"vertical stress $\sigma_z$ [kPa]")
    ax.set_ylabel("void ratio [-]")
    b = ax.twinx()
    broken = np.asarray(r["broken_ratio_tension"], float) + np.asarray(r["broken_ratio_shear"], float)
    b.semilogx(sz[keep] / 1e3, broken[keep] * 100, ":", color="C1", lw=1.2, label="broken bonds")
    b.set_ylabel("broken bonds [%]", color="C1")
    b.tick_params(axis="y", colors="C1")
    b.set_ylim(0, 100)
    lines = ax.get_legend_handles_labels()
    lines2 = b.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], fontsize=8, loc="lower left")
    ax.set_title(t.summary.get("case", os.path.basename(t.folder)))
    fig.tight_layout()
    return fig


def sweep(values, series, key, quantity="sigma0_Pa", bootstrap=1000, level=0.95, seed=0):
    """A parameter sweep of crushing series: the Weibull `quantity` (sigma0_Pa or m) of each
    series against the swept value, with bootstrap `level` intervals as error bars."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 4))
    y, lo, hi = [], [], []
    for s in _series_list(list(series)):
        fit = s.fit_weibull()
        band = s.bootstrap(samples=bootstrap, level=level, seed=seed)
        scale = 1e-6 if quantity == "sigma0_Pa" else 1.0
        y.append(fit[quantity] * scale)
        lo.append(band[quantity][0] * scale)
        hi.append(band[quantity][1] * scale)
    y, lo, hi = map(np.asarray, (y, lo, hi))
    ax.errorbar(values, y, yerr=[np.maximum(y - lo, 0), np.maximum(hi - y, 0)], fmt="o-", capsize=3,
                label=f"Weibull fit, bootstrap {level:.0%} interval")
    ax.set_xlabel(key)
    ax.set_ylabel(r"$\sigma_0$ [MPa]" if quantity == "sigma0_Pa" else "Weibull modulus m [-]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig
