#!/usr/bin/env python3
"""Issue 32's benchmark: the cost of a Python callback every 100 steps on the 25k fixture.

    PYTHONPATH=build/python OMP_NUM_THREADS=1 /usr/bin/python3 bench/python_callback.py [fixture] [steps] [repeats]

The fixture (default ../shared/bench/packing_25k.txt, or bench/packing_25k.txt if copied there) is
loaded into crushlab.Simulation as bench/peers.sh's `crushlab bench contacts` and LAMMPS run it:
E 90 GPa, nu 0.08, mu 0.55, rho 2650, six walls (the top one moving down at 0.01 m/s), gravity,
dt = 5e-8 s. Each repeat runs `steps` steps without a callback and `steps` with one every 100
steps that reads a view (the mean height); prints both medians and their ratio. Measure on an
otherwise idle machine (the guide: never quote a timing taken beside another job).
"""
import os, statistics, sys, time

import crushlab

here = os.path.dirname(os.path.abspath(__file__))
default = os.path.join(here, "packing_25k.txt")
if not os.path.exists(default):
    default = os.path.join(here, "..", "..", "shared", "bench", "packing_25k.txt")
path = sys.argv[1] if len(sys.argv) > 1 else default
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 3

with open(path) as f:
    head = f.readline().split()
    Lx, Ly, Lz = (float(v) for v in head[-3:])
    balls = [tuple(float(v) for v in line.split()) for line in f if line.strip()]
sim = crushlab.Simulation(gravity=(0, 0, -9.81), local_damping=0.0)
sim.add_material(E=90e9, nu=0.08, density=2650.0, friction=0.55)
for x, y, z, r in balls:
    sim.add_sphere((x, y, z), r)
for point, normal, v in [((0, 0, 0), (0, 0, 1), 0.0), ((0, 0, Lz), (0, 0, -1), -0.01), ((0, 0, 0), (1, 0, 0), 0.0),
                         ((Lx, 0, 0), (-1, 0, 0), 0.0), ((0, 0, 0), (0, 1, 0), 0.0), ((0, Ly, 0), (0, -1, 0), 0.0)]:
    sim.add_wall(point, normal, friction=0.0, velocity=(0, 0, v))
sim.set_time_step(5e-8, "bench: the fixture's step")
sim.run(steps=100)  # neighbour lists and first contacts outside the timing
z = sim.positions[:, 2]
seen = []
t = {"none": [], "callback": []}
for _ in range(repeats):
    for label in t:
        t0 = time.perf_counter()
        if label == "none":
            sim.run(steps=steps)
        else:
            sim.run(steps=steps, every=100, callback=lambda s: seen.append(float(z.mean())))
        t[label].append(time.perf_counter() - t0)
a, b = statistics.median(t["none"]), statistics.median(t["callback"])
print(f"{len(balls)} spheres, {steps} steps x {repeats}: without a callback {a:.3f} s "
      f"({len(balls) * steps / a / 1e6:.2f} M particle-steps/s), with one every 100 steps {b:.3f} s; "
      f"ratio {b / a:.4f} (median of {repeats})")
