"""A stress-controlled triaxial test scripted in Python alone (no C++ protocol): copies of a bonded
macrograin in a box of six walls, servo-controlled from a callback, first isotropically to a confining
pressure, then sheared by the top and bottom walls at a constant strain rate while the four lateral
walls keep the confining stress. Writes triaxial.csv and triaxial.{png,pdf} (q, volumetric strain and
broken bonds against axial strain).
    PYTHONPATH=build/python /usr/bin/python3 examples/triaxial.py [--copies 2] [--shear-steps 40000] ..."""
import argparse
import csv
import os
import tomllib

import numpy as np

import crushlab

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--grain", default="cases/grains/grain_2mm_normal.txt", help="ball x y z r / bond i j lines")
ap.add_argument("--case", default="cases/crush/crush_2mm_reference.toml", help="[material] and [bond] (report Table 3)")
ap.add_argument("--copies", type=int, default=2, help="grains per box side (copies^3 grains)")
ap.add_argument("--pressure", type=float, default=1e6, help="confining pressure [Pa]")
ap.add_argument("--strain-rate", type=float, default=20.0, help="axial strain rate of the shearing [1/s]")
ap.add_argument("--iso-steps", type=int, default=100000, help="most steps of the isotropic stage")
ap.add_argument("--shear-steps", type=int, default=150000, help="steps of the deviatoric stage")
ap.add_argument("--every", type=int, default=50, help="servo update and record every N steps")
ap.add_argument("--gain", type=float, default=3e-6, help="servo gain G [m/(s Pa)]")
ap.add_argument("--max-speed", type=float, default=0.2, help="servo: cap of the wall speed [m/s]")
ap.add_argument("--tolerance", type=float, default=0.02, help="isotropic stage: |sigma_axis/p - 1| below it")
ap.add_argument("--out", default="results/triaxial", help="output folder")
a = ap.parse_args()

# --- the specimen: copies of the grain on a cubic lattice, each copy with its own bonds ---------------
balls, bonds = [], []
for line in open(a.grain):
    w = line.split()
    if w and w[0] == "ball":
        balls.append([float(v) for v in w[1:5]])
    elif w and w[0] == "bond":
        bonds.append((int(w[1]), int(w[2])))
balls = np.array(balls)
case = tomllib.load(open(a.case, "rb"))
mat, bond = case["material"], case["bond"]
lo, hi = (balls[:, :3] - balls[:, 3:]).min(0), (balls[:, :3] + balls[:, 3:]).max(0)
cell = (hi - lo) * 1.001  # bounding boxes of neighbouring copies just apart

sim = crushlab.Simulation(local_damping=0.7)  # quasi-static: PFC-style local damping
sim.add_material(E=mat["young_modulus"], nu=mat["poisson_ratio"], density=mat["density"], friction=mat["friction"])
for c in np.ndindex(a.copies, a.copies, a.copies):
    first = len(sim)
    for x, y, z, r in balls:
        sim.add_sphere(np.array([x, y, z]) - lo + np.array(c) * cell, r)
    for i, j in bonds:
        sim.add_bond(first + i, first + j, normal_stiffness=bond["normal_stiffness"],
                     shear_stiffness=bond["shear_stiffness"], tensile_strength=bond["tensile_strength"],
                     shear_strength=bond["shear_strength"], radius_multiplier=bond["radius_multiplier"])
size = a.copies * cell
walls = []  # x-, x+, y-, y+, z-, z+ : normals towards the particles; with the platens' friction (frictionless
# walls let a lone grain roll and lose contact)
for axis in range(3):
    for side in (0, 1):
        n = np.zeros(3)
        n[axis] = 1.0 if side == 0 else -1.0
        walls.append(sim.add_wall(point=tuple(size * side), normal=tuple(n), friction=case["compression"]["platen_friction"]))
sim.auto_time_step(safety=0.8)

# --- the servo: inward wall speed G (sigma_target - sigma), capped at max-speed ----------------------
# Stable while G * (specimen stiffness [Pa/m]) * dt * every < 1: the 2 mm grain between walls, about
# 5e10 Pa/m (1 MPa for ~20 um of wall travel), dt ~ 1.6e-8 s, every 50 -> G < 2.5e-5.

def box():
    """Edge lengths and the six wall stresses (force / current face area, compression positive)."""
    pts = np.array([w.point for w in walls])
    edge = np.array([pts[2 * k + 1, k] - pts[2 * k, k] for k in range(3)])
    area = np.prod(edge) / edge
    sigma = np.array([-np.dot(w.force, w.normal) / area[i // 2] for i, w in enumerate(walls)])
    return edge, sigma


def servo(sigma, axes):
    """Both walls of each controlled axis at the speed from the axis stress (the mean of its pair): the
    box stays symmetric, and a loose fragment pushed by one wall cannot drag the specimen along."""
    for k in axes:
        v = float(np.clip(a.gain * (a.pressure - sigma[2 * k:2 * k + 2].mean()), -a.max_speed, a.max_speed))
        for w in walls[2 * k:2 * k + 2]:
            w.velocity = tuple(v * np.array(w.normal))


rows, state = [], {"stage": "isotropic", "ref": None}


def record(s):
    edge, sigma = box()
    servo(sigma, (0, 1, 2) if state["stage"] == "isotropic" else (0, 1))  # shearing: the lateral axes only
    sx, sy, sz = sigma[0:2].mean(), sigma[2:4].mean(), sigma[4:6].mean()
    ref = state["ref"] if state["ref"] is not None else edge
    rows.append(dict(step=s.step_count, time=s.time, stage=state["stage"],
                     axial_strain=1 - edge[2] / ref[2], volumetric_strain=1 - np.prod(edge) / np.prod(ref),
                     sigma_x=sx, sigma_y=sy, sigma_z=sz, p=(sx + sy + sz) / 3, q=sz - (sx + sy) / 2,
                     lateral_error=max(abs(sx / a.pressure - 1), abs(sy / a.pressure - 1)),
                     broken_bonds=int(np.count_nonzero(s.bond_failures))))
    state["sigma"] = np.array([sx, sy, sz])


# --- stage 1: isotropic, until the three axis stresses are within the tolerance (or iso-steps) --------
done = 0
while done < a.iso_steps:
    sim.run(steps=a.every, every=a.every, callback=record)
    done += a.every
    if np.abs(state["sigma"] / a.pressure - 1).max() < a.tolerance:
        break
converged = np.abs(state["sigma"] / a.pressure - 1).max() < a.tolerance
print(f"isotropic: {done} steps of {sim.time_step:.3g} s, converged {converged}, stresses/p = {np.round(state['sigma'] / a.pressure, 3)}")

# --- stage 2: deviatoric, top and bottom walls at constant strain rate, lateral walls servo-controlled
state["stage"], state["ref"] = "deviatoric", box()[0]
speed = 0.5 * a.strain_rate * state["ref"][2]
walls[4].velocity, walls[5].velocity = (0, 0, speed), (0, 0, -speed)
sim.run(steps=a.shear_steps, every=a.every, callback=record)
last = rows[-1]
print(f"deviatoric: {a.shear_steps} steps, axial strain {last['axial_strain']:.4f}, q = {last['q'] / 1e6:.3f} MPa, "
      f"broken bonds {last['broken_bonds']} of {len(sim.bond_failures)}")

# --- outputs -----------------------------------------------------------------------------------------
os.makedirs(a.out, exist_ok=True)
with open(os.path.join(a.out, "triaxial.csv"), "w", newline="") as f:
    out = csv.DictWriter(f, fieldnames=list(rows[0]))
    out.writeheader()
    out.writerows(rows)

import matplotlib  # noqa: E402  (only for the plot)
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

shear = [r for r in rows if r["stage"] == "deviatoric"]
ea = [100 * r["axial_strain"] for r in shear]
fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(6, 6))
ax1.plot(ea, [r["q"] / 1e6 for r in shear], "k-")
ax1.set_ylabel("deviator stress q [MPa]")
ax1.set_title(f"triaxial, {a.copies ** 3} grains, confining {a.pressure / 1e6:g} MPa")
ax1b = ax1.twinx()
ax1b.plot(ea, [r["broken_bonds"] for r in shear], "r:")
ax1b.set_ylabel("broken bonds", color="r")
ax2.plot(ea, [100 * r["volumetric_strain"] for r in shear], "b-")
ax2.set_ylabel("volumetric strain [%] (compression +)")
ax2.set_xlabel("axial strain [%]")
fig.tight_layout()
for ext in ("png", "pdf"):
    fig.savefig(os.path.join(a.out, f"triaxial.{ext}"))
print("wrote", os.path.join(a.out, "triaxial.{csv,png,pdf}"))
