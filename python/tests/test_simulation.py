"""crushlab.Simulation (python/simulation.cpp): the engine scripted from Python, against analytic
solutions, and the NumPy views of its state."""
import gc
import math
import time
import traceback

import numpy as np
import pytest

import crushlab

E, NU, RHO = 70e9, 0.25, 2500.0  # glass-like, as tests/test_hertz_impact.cpp


def test_free_fall_onto_a_wall():
    # A sphere of radius R released at rest with its centre at h0 above a wall at z = 0 touches it at
    # t* = sqrt(2 (h0 - R) / g) with speed g t*. Velocity Verlet integrates a constant force exactly
    # (up to rounding): before contact z and v match the closed form to 1e-9 (relative), and the
    # first contact falls within the step that crosses t*.
    g, R, h0, dt = 9.81, 1e-3, 3e-3, 1e-6
    sim = crushlab.Simulation(gravity=(0, 0, -g))
    sim.add_material(E=E, nu=NU, density=RHO)
    sim.add_sphere((0, 0, h0), R)
    base = sim.add_wall(point=(0, 0, 0), normal=(0, 0, 1))
    sim.set_time_step(dt, "test: free fall")
    t_star = math.sqrt(2 * (h0 - R) / g)
    sim.run(until=t_star - 3 * dt)
    assert base.contacts == 0
    t = sim.time
    assert abs(t - (t_star - 3 * dt)) <= 0.5 * dt
    z, vz = sim.positions[0, 2], sim.velocities[0, 2]
    assert z == pytest.approx(h0 - 0.5 * g * t * t, rel=1e-9)
    assert vz == pytest.approx(-g * t, rel=1e-9)
    touched = []
    sim.run(steps=6, every=1, callback=lambda s: touched.append((s.time, base.contacts)))
    first = next(tc for tc, n in touched if n > 0)
    assert t_star <= first < t_star + dt
    assert sim.time_step_reason == "test: free fall"


def hertz_duration(m_star, r_star, e_star, v):
    # docs/physics.md §5; tests/test_hertz_impact.cpp
    return 2.868 * (m_star * m_star / (r_star * e_star * e_star * v)) ** 0.2


def test_hertz_impact_of_two_spheres():
    # Two equal spheres head-on at +-v, no gravity, damping or friction: the contact lasts the Hertz
    # t_c. 200 steps per contact (the C++ test uses 2000 and 1%): tolerance 2% on t_c, measured
    # between the interpolated zero crossings of the geometric overlap read from the views.
    R, v = 1e-3, 0.5
    m = RHO * 4 / 3 * math.pi * R ** 3
    m_star, r_star, e_star = m / 2, R / 2, E / (2 * (1 - NU * NU))
    t_c = hertz_duration(m_star, r_star, e_star, 2 * v)
    delta_max = (15 * m_star * (2 * v) ** 2 / (16 * e_star * math.sqrt(r_star))) ** 0.4
    sim = crushlab.Simulation()
    sim.add_material(E=E, nu=NU, density=RHO)
    sim.add_sphere((0, 0, 0), R, velocity=(v, 0, 0))
    sim.add_sphere((2 * R + 0.2 * delta_max, 0, 0), R, velocity=(-v, 0, 0))
    sim.set_time_step(t_c / 200, "test: 200 steps per contact")
    x = sim.positions  # a view: read at every callback without fetching again
    samples = []
    sim.run(steps=600, every=1, callback=lambda s: samples.append((s.time, 2 * R - (x[1, 0] - x[0, 0]))))
    crossings = []
    for (t0, u0), (t1, u1) in zip(samples, samples[1:]):
        if (u0 <= 0 < u1) or (u0 > 0 >= u1):
            crossings.append(t0 + (t1 - t0) * u0 / (u0 - u1))
    assert len(crossings) == 2, "the spheres should touch once and separate"
    duration = crossings[1] - crossings[0]
    print(f"Hertz impact: contact duration {duration:.6e} s, theory {t_c:.6e} s, rel. error {duration / t_c - 1:+.2%}")
    assert duration == pytest.approx(t_c, rel=0.02)
    # elastic: the velocities are reversed (to the accuracy of 200 steps, 1e-3)
    assert sim.velocities[:, 0] == pytest.approx([-v, v], rel=1e-3)


def test_bonded_pair_oscillates_axially():
    # Two equal spheres (mass m) bonded at touch by a parallel bond of normal stiffness k_n per unit
    # area and section A = pi (R/2)^2, pulled apart at +-u: the relative motion is a harmonic
    # oscillator of stiffness K = k_n A and reduced mass m/2, so the gap returns to zero after
    # pi / omega, omega = sqrt(2 K / m), with the largest stretch 2 u / omega. 200 steps per half
    # period: tolerance 1e-3 on both (Verlet's period error is ~(omega dt)^2 / 24 = 1e-5).
    R, u, kn = 1e-3, 0.05, 4.75e14
    m = RHO * 4 / 3 * math.pi * R ** 3
    omega = math.sqrt(2 * kn * math.pi * (0.5 * R) ** 2 / m)
    sim = crushlab.Simulation()
    sim.add_material(E=E, nu=NU, density=RHO)
    sim.add_sphere((0, 0, 0), R, velocity=(-u, 0, 0))
    sim.add_sphere((2 * R, 0, 0), R, velocity=(u, 0, 0))
    assert sim.add_bond(0, 1, normal_stiffness=kn, shear_stiffness=kn / 2) == 0
    for i, j in ((0, 1), (1, 0)):  # a second bond of the pair would double it: refused
        with pytest.raises(ValueError, match="bonded already"):
            sim.add_bond(i, j, normal_stiffness=kn, shear_stiffness=kn / 2)
    sim.set_time_step(math.pi / omega / 200, "test: 200 steps per half period")
    x = sim.positions
    samples = []
    sim.run(steps=300, every=1, callback=lambda s: samples.append((s.time, x[1, 0] - x[0, 0] - 2 * R)))
    stretch = max(g for _, g in samples)
    back = next(t0 + (t1 - t0) * g0 / (g0 - g1) for (t0, g0), (t1, g1) in zip(samples, samples[1:]) if g0 > 0 >= g1)
    assert back == pytest.approx(math.pi / omega, rel=1e-3)
    assert stretch == pytest.approx(2 * u / omega, rel=1e-3)
    assert list(sim.bond_failures) == [0]
    with pytest.raises(RuntimeError, match="frozen"):
        sim.add_bond(0, 1, normal_stiffness=kn, shear_stiffness=kn)


def small_sim(n=3):
    sim = crushlab.Simulation(gravity=(0, 0, -9.81))
    sim.add_material(E=E, nu=NU, density=RHO, friction=0.3)
    for i in range(n):
        sim.add_sphere((3e-3 * i, 0, 2e-3), 1e-3)
    sim.set_time_step(1e-7, "test")
    return sim


def test_views_are_views_and_outlive_the_simulation():
    sim = small_sim()
    x, v, f, r = sim.positions, sim.velocities, sim.forces, sim.radii
    assert x.shape == (3, 3) and v.shape == (3, 3) and f.shape == (3, 3) and r.shape == (3,)
    assert x.dtype == np.float64 and x.base is sim  # the view keeps the Simulation alive
    before = x.copy()
    sim.run(steps=100)
    assert np.all(x[:, 2] < before[:, 2])  # the engine moved them: visible without fetching again
    assert np.shares_memory(x, sim.positions)
    v[1, 0] = 0.25  # writing the view is writing the engine's state
    sim.run(steps=10)
    assert sim.positions[1, 0] == pytest.approx(3e-3 + 0.25 * sim.time_step * 10, rel=1e-12)
    assert f[0, 2] == pytest.approx(-9.81 * sim.masses[0], rel=1e-12)
    with pytest.raises(ValueError):
        f[0, 0] = 1.0  # forces, radii and masses are read-only
    with pytest.raises(ValueError):
        r[0] = 1.0
    last = x.copy()
    del sim
    gc.collect()
    assert np.array_equal(x, last)  # still the engine's memory, still valid
    assert float(r.sum()) == pytest.approx(3e-3)


def test_set_up_frozen_once_a_view_exists():
    sim = small_sim()
    _ = sim.positions
    with pytest.raises(RuntimeError, match="frozen"):
        sim.add_sphere((0, 0, 1), 1e-3)


def test_raising_callback_stops_the_run():
    sim = small_sim()
    calls = []

    def probe(s):
        calls.append(s.step_count)
        if len(calls) == 3:
            raise KeyError("stop here")

    with pytest.raises(KeyError, match="stop here") as info:
        sim.run(steps=10_000, every=100, callback=probe)
    assert calls == [100, 200, 300]
    assert sim.step_count == 300  # stopped right at the raising call
    assert "probe" in [frame.name for frame in traceback.extract_tb(info.tb)]  # the Python traceback
    sim.run(steps=50)  # the simulation is still usable
    assert sim.step_count == 350


def test_bad_shapes_and_arguments_are_refused():
    sim = small_sim()
    with pytest.raises(ValueError, match=r"expected shape \(3, 3\) float64, got \(2, 3\)"):
        sim.velocities = np.zeros((2, 3))
    with pytest.raises(ValueError, match=r"expected shape \(3, 3\) float64, got \(9,\)"):
        sim.positions = np.zeros(9)
    with pytest.raises(ValueError, match="got dtype float32"):
        sim.velocities = np.zeros((3, 3), dtype=np.float32)
    with pytest.raises(ValueError, match=r"expected 3 numbers"):
        sim.add_sphere((0, 0), 1e-3)
    with pytest.raises(ValueError, match="material 5 is not defined"):
        sim.add_sphere((0, 0, 0), 1e-3, material=5)
    with pytest.raises(ValueError, match="are not two of the 3 spheres"):
        sim.add_bond(0, 7, normal_stiffness=1e14, shear_stiffness=1e14)
    with pytest.raises(ValueError, match="exactly one of"):
        sim.run(steps=1, until=1.0)
    with pytest.raises(ValueError, match="every=N"):
        sim.run(steps=1, callback=print)
    sim.velocities = np.ones((3, 3))  # the right shape is copied in
    assert np.array_equal(sim.velocities, np.ones((3, 3)))


def test_wall_velocity_settable():
    sim = crushlab.Simulation()
    sim.add_material(E=E, nu=NU, density=RHO)
    sim.add_sphere((0, 0, 5e-3), 1e-3)
    top = sim.add_wall((0, 0, 1e-2), (0, 0, -1), name="top")
    sim.set_time_step(1e-7, "test")
    sim.run(steps=10)
    assert top.point == (0, 0, 1e-2)
    top.velocity = (0, 0, -0.1)
    with pytest.raises(ValueError):
        top.velocity = (1, 2)
    sim.run(steps=1000)
    assert top.point[2] == pytest.approx(1e-2 - 0.1 * 1000 * 1e-7, rel=1e-9)
    assert top.name == "top" and top.index == 0


def test_auto_time_step():
    sim = small_sim()
    critical = sim.auto_time_step()
    assert 0 < sim.time_step <= critical
    assert sim.time_step_reason.startswith("automatic")


def lattice_pack(n_side, nz):
    """n_side x n_side x nz spheres of 1 mm on a 2.2 mm lattice in a box, falling under gravity."""
    rng = np.random.default_rng(1)
    sim = crushlab.Simulation(gravity=(0, 0, -9.81), local_damping=0.3)
    sim.add_material(E=E, nu=NU, density=RHO, friction=0.3)
    a, R = 2.2e-3, 1e-3
    for i in range(n_side):
        for j in range(n_side):
            for k in range(nz):
                c = (a * (i + 0.5), a * (j + 0.5), a * (k + 0.5)) + rng.uniform(-0.05, 0.05, 3) * a
                sim.add_sphere(tuple(c), R * rng.uniform(0.9, 1.0))
    L = a * n_side
    for point, normal in [((0, 0, 0), (0, 0, 1)), ((0, 0, 0), (1, 0, 0)), ((L, 0, 0), (-1, 0, 0)),
                          ((0, 0, 0), (0, 1, 0)), ((0, L, 0), (0, -1, 0))]:
        sim.add_wall(point, normal, friction=0.3)
    sim.set_time_step(5e-8, "test")
    return sim


def test_callback_overhead_measured():
    # Measured, not asserted (the machine is shared): a callback every 100 steps reading a view,
    # against the same steps without a callback, on a 2000-particle pack (best of 3 each).
    steps, every = 5000, 100
    sim = lattice_pack(10, 20)
    sim.run(steps=10)  # initialise outside the timing
    z = sim.positions[:, 2]
    heights = []
    best = {"none": math.inf, "callback": math.inf}
    for _ in range(3):
        for label in best:
            t0 = time.perf_counter()
            if label == "none":
                sim.run(steps=steps)
            else:
                sim.run(steps=steps, every=every, callback=lambda s: heights.append(float(z.mean())))
            best[label] = min(best[label], time.perf_counter() - t0)
    assert sim.step_count == 10 + 6 * steps and len(heights) == 3 * steps // every
    print(f"callback overhead, {len(sim)} particles, {steps} steps, a callback every {every}: "
          f"{best['none']:.3f} s without, {best['callback']:.3f} s with, ratio {best['callback'] / best['none']:.3f}")


def test_a_non_finite_state_set_from_python_is_refused():
    sim = crushlab.Simulation()
    sim.add_material(E=E, nu=NU, density=RHO)
    sim.add_sphere((0, 0, 0), 1e-3)
    sim.add_sphere((3e-3, 0, 0), 1e-3)
    sim.set_time_step(1e-7, "test")
    sim.run(steps=2)
    v = sim.velocities.copy()
    v[1, 2] = np.inf
    sim.velocities = v
    with pytest.raises(crushlab.RunFailed, match="non-finite state before the run"):
        sim.run(steps=1)


@pytest.mark.parametrize("bad", [dict(E=np.inf), dict(E=0.0), dict(friction=np.inf), dict(friction=-0.1),
                                 dict(damping_ratio=1.5), dict(density=np.nan), dict(nu=0.5)])
def test_materials_outside_the_case_ranges_are_refused(bad):
    args = dict(E=E, nu=NU, density=RHO, friction=0.5, damping_ratio=0.1)
    args.update(bad)
    with pytest.raises(ValueError, match="is not in .*the scene case.s ranges"):
        crushlab.Simulation().add_material(**args)
