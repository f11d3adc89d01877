#!/usr/bin/env python3
"""Our characteristic points beside the report's Tables 15-16 (dense specimen, reference grains).

Usage: python3 scripts/oedometer_table15.py <report dir> [dense|loose] > table.md
<report dir> is the folder `crushlab oedometer-report` wrote (its summary.json), best made with
`--points-stress 27e3,112e3,1286e3,3733e3,10304e3,40412e3` so that the points stand at the
report's stresses. Prints a Markdown table: one row per quantity, one column per point, each cell
"ours / report" (the report's values are those of Tables 15 and 16, for the dense specimen; the
report gives none for the loose one, whose cells show ours only), then K0 and Bauer's fit.
Python standard library only.
"""
import json
import sys

# Report Tables 15-16: dense specimen, reference grains, Points 1-6
REPORT = {
    "load_step": [2, 6, 15, 41, 62, 69],
    "sigma_z_kPa": [27, 112, 1286, 3733, 10304, 40412],
    "core_void_ratio": [2.05, 2.03, 1.80, 1.36, 0.87, 0.72],
    "broken_percent": [0.014, 0.077, 1.35, 18.5, 48.4, 80.3],
    "contacts_without_bond": [567, 720, 1811, 5582, 21057, 48630],
    "mode_N": [0.02, 0.65, 5, 3.5, 4, 10],
    "grains": [285, 313, 775, 5007, 11610, 19179],
}
K0_REPORT = {"dense": 0.42, "loose": 0.46}


def fmt(x):
    if isinstance(x, int):
        return f"{x:,}".replace(",", " ")
    if x == 0:
        return "0"
    if abs(x) >= 100:
        return f"{x:.0f}"
    return f"{x:.3g}"


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    which = sys.argv[2] if len(sys.argv) == 3 else "dense"
    if which not in K0_REPORT:
        sys.exit(f"oedometer_table15.py: specimen '{which}': allowed dense or loose")
    s = json.load(open(sys.argv[1] + "/summary.json"))
    pts = s["points"]
    ours = {
        "load_step": [p["load_step"] for p in pts],
        "sigma_z_kPa": [p["sigma_z_Pa"] / 1e3 for p in pts],
        "core_void_ratio": [p["core_void_ratio"] for p in pts],
        "broken_percent": [100 * p["broken_ratio"] for p in pts],
        "contacts_without_bond": [p["contacts_without_bond"] for p in pts],
        "mode_N": [p["mode_all_N"] for p in pts],
        "grains": [p["clusters"] for p in pts],
    }
    names = {
        "load_step": "end of load step",
        "sigma_z_kPa": "σ_z [kPa]",
        "core_void_ratio": "core void ratio",
        "broken_percent": "broken bonds [%]",
        "contacts_without_bond": "contacts without a bond",
        "mode_N": "mode of the force distribution [N]",
        "grains": "grains (clusters, Table 16)",
    }
    n = len(pts)
    print("| quantity | " + " | ".join(f"point {i + 1}" for i in range(n)) + " |")
    print("|---|" + "---|" * n)
    for key, label in names.items():
        cells = []
        for i in range(n):
            o = ours[key][i]
            if which == "dense" and i < len(REPORT[key]):
                cells.append(f"{fmt(o)} / {fmt(REPORT[key][i])}")
            else:
                cells.append(fmt(o))
        print(f"| {label} | " + " | ".join(cells) + " |")
    lat = s["lateral_stresses"]
    if lat.get("available"):
        kink = lat.get("bilinear", {})
        print(f"\nK0 = {lat['K0']:.3f} (R² {lat['K0_r2']:.4f}) against the report's {K0_REPORT[which]}"
              + (f"; bilinear kink at σ_z = {kink['kink_sigma_z_Pa'] / 1e6:.1f} MPa (report: near 70 MPa), slopes "
                 f"{kink['slope_below']:.3f} / {kink['slope_above']:.3f}" if kink else ""))
    b = s["bauer"]
    if b.get("available"):
        o = b["overall"]
        print(f"Bauer (overall e): e0 = {o['e0']:.3f}, h_s = {o['hs_Pa'] / 1e6:.2f} ± {o['se_hs_Pa'] / 1e6:.2f} MPa, "
              f"n = {o['n']:.3f} ± {o['se_n']:.3f} (R² {o['r2']:.4f}); clastic yield σ_z = "
              f"{b['clastic_yield_sigma_z_Pa'] / 1e3:.0f} kPa, limiting curve from σ_z = {b['limiting_curve_sigma_z_Pa'] / 1e6:.2f} MPa")


if __name__ == "__main__":
    main()
