"""crushlab.Simulation's contact, wall-contact and bond lists, servo walls and clumps
(python/simulation.cpp), each against a computation of its own: Hertz's law, Newton's third law
and the balance of each ball, a stack's weight, a rigid body's spin, and bad input refused."""
import math

import numpy as np
import pytest

import crushlab
from crushlab import results

E, NU, RHO = 70e9, 0.25, 2500.0
G = E / (2 * (1 + NU))
E_BALL = E / (2 * (1 - NU * NU))  # ball-ball E* of two equal materials (docs/physics.md §1)
E_WALL = E / (1 - NU * NU)        # a ball on the rigid wall (contact/pair_properties.cpp, rigid Hertz)
G_BALL = G / (2 * (2 - NU))       # ball-ball G* (Mindlin)


def hertz(e_star, r_star, overlap):
    return 4.0 / 3.0 * e_star * math.sqrt(r_star) * overlap ** 1.5


def hertz_overlap(e_star, r_star, force):
    return (3 * force / (4 * e_star * math.sqrt(r_star))) ** (2 / 3)


def sphere_mass(R):
    return RHO * 4 / 3 * math.pi * R ** 3


def test_two_sphere_overlap_is_hertz():
    # Two equal spheres at rest overlapping by delta along a slanted line: one contact, the Hertz
    # force 4/3 E* sqrt(R*) delta^1.5 (R* = R/2) pushing them apart along the line of centres.
    R, delta = 1e-3, 1e-6
    n = np.array([1.0, 2.0, 2.0]) / 3.0
    sim = crushlab.Simulation()
    sim.add_material(E=E, nu=NU, density=RHO, friction=0.5)
    sim.add_sphere((0, 0, 0), R)
    sim.add_sphere(tuple((2 * R - delta) * n), R)
    sim.set_time_step(1e-8, "test")
    assert len(sim.contacts()) == 0  # not initialised: no contacts evaluated yet
    sim.run(steps=0)  # initialises: the forces at the initial state
    c = sim.contacts()
    assert isinstance(c, results.Table) and len(c) == 1
    assert c.units["normal_force"] == "N" and c.units["overlap"] == "m" and c.units["point"] == "m"
    F = hertz(E_BALL, R / 2, delta)
    assert (c["first"][0], c["second"][0]) == (0, 1) and c["first"].dtype == np.int64
    assert c["overlap"][0] == pytest.approx(delta, rel=1e-9)
    assert c["normal_force"][0] == pytest.approx(F, rel=1e-9)
    assert c["normal"][0] == pytest.approx(n, rel=1e-12)
    assert c["force_on_first"][0] == pytest.approx(-F * n, rel=1e-9)
    assert np.array_equal(c["normal_force_on_first"], c["force_on_first"])
    assert np.all(c["tangential_force_on_first"] == 0) and not c["bonded"][0]
    assert c["point"][0] == pytest.approx((R - delta / 2) * n, rel=1e-9)  # mid-overlap on the line of centres
    assert sim.forces == pytest.approx(np.array([-F * n, F * n]), rel=1e-12)  # no gravity: the contact alone
    assert sim.pair_state(0, 1)["normal_force"] == pytest.approx(F, rel=1e-12)


def test_tangential_force_is_mindlin_and_splits_the_total():
    # The same pair with the second sphere sliding across the normal at u: after one step the
    # Mindlin spring holds k_s u dt (k_s = 8 G* sqrt(R* delta)), on the first ball along +u (the
    # second drags it), perpendicular to the normal, normal + tangential = total.
    R, delta, u, dt = 1e-3, 1e-6, 1e-3, 1e-8
    sim = crushlab.Simulation()
    sim.add_material(E=E, nu=NU, density=RHO, friction=0.5)
    sim.add_sphere((0, 0, 0), R)
    sim.add_sphere((2 * R - delta, 0, 0), R, velocity=(0, u, 0))
    sim.set_time_step(dt, "test")
    sim.run(steps=1)
    c = sim.contacts()
    ft, fn, n = c["tangential_force_on_first"][0], c["normal_force_on_first"][0], c["normal"][0]
    ks = 8 * G_BALL * math.sqrt(R / 2 * delta)
    assert ft[1] == pytest.approx(ks * u * dt, rel=1e-3)
    assert abs(np.dot(ft, n)) <= 1e-15 * c["normal_force"][0]  # rounding of the split of the total
    assert fn + ft == pytest.approx(c["force_on_first"][0], rel=1e-12)
    assert np.linalg.norm(ft) <= 0.5 * c["normal_force"][0]  # within Coulomb's bound


def test_stack_on_a_wall_carries_its_weight():
    # Three equal spheres stacked on a base wall under gravity, settled with local damping: the
    # contact k-(k+1) carries the weight of the spheres above it, the wall the weight of all three
    # (Hertz overlaps for each); the wall's force is minus the sum of its contacts' forces.
    g, R = 9.81, 1e-3
    m = sphere_mass(R)
    sim = crushlab.Simulation(gravity=(0, 0, -g), local_damping=0.7)
    sim.add_material(E=E, nu=NU, density=RHO, friction=0.3)
    for k in range(3):
        sim.add_sphere((0, 0, R + 2 * R * k), R)
    base = sim.add_wall((0, 0, 0), (0, 0, 1), friction=0.3, name="base")
    sim.auto_time_step()
    sim.run(steps=20000)
    c, w = sim.contacts(), sim.wall_contacts()
    assert len(c) == 2 and len(w) == 1
    order = np.argsort(c["first"])
    for k, carried in zip(order, (2, 1)):  # contact (0, 1) carries two spheres, (1, 2) one
        assert c["normal_force"][k] == pytest.approx(carried * m * g, rel=1e-6)
        assert c["overlap"][k] == pytest.approx(hertz_overlap(E_BALL, R / 2, carried * m * g), rel=1e-5)
    assert w["wall"][0] == base.index and w["particle"][0] == 0 and w.units["normal_force"] == "N"
    assert w["normal_force"][0] == pytest.approx(3 * m * g, rel=1e-6)
    assert w["overlap"][0] == pytest.approx(hertz_overlap(E_WALL, R, 3 * m * g), rel=1e-5)
    assert np.array(base.force) == pytest.approx(-w["force_on_particle"].sum(axis=0), rel=1e-12, abs=1e-18)
    assert base.force[2] == pytest.approx(-3 * m * g, rel=1e-6)
    assert w["point"][0][2] == pytest.approx(0.0, abs=1e-15)


def test_every_ball_balance_is_its_contacts():
    # A falling, colliding pack with friction: the force on every ball is exactly its weight plus
    # the listed contact forces (on the first ball +F, on the second -F: Newton's third law) and its
    # wall contacts; and each wall's force is minus the sum of its contacts.
    rng = np.random.default_rng(2)
    sim = crushlab.Simulation(gravity=(0, 0, -9.81), local_damping=0.3)
    sim.add_material(E=E, nu=NU, density=RHO, friction=0.3)
    a, n = 2.0e-3, 4  # spheres of 0.998-1 mm on a 2 mm lattice in a box, shaken: they settle onto each other
    for c in np.ndindex(n, n, n):
        r = 1e-3 * rng.uniform(0.998, 1.0)
        sim.add_sphere(tuple(a * (np.array(c) + 0.5) + (0, 0, r - 1e-3)), r, velocity=tuple(rng.uniform(-0.05, 0.05, 3)))
    for point, normal in [((0, 0, 0), (0, 0, 1)), ((0, 0, 0), (1, 0, 0)), ((a * n, 0, 0), (-1, 0, 0)),
                          ((0, 0, 0), (0, 1, 0)), ((0, a * n, 0), (0, -1, 0))]:
        sim.add_wall(point, normal, friction=0.3)
    sim.auto_time_step()
    sim.run(steps=20000)
    c, w = sim.contacts(), sim.wall_contacts()
    assert len(c) > 20 and len(w) > 5 and np.all(np.any(c["tangential_force_on_first"] != 0, axis=1))
    total = np.outer(sim.masses, (0, 0, -9.81))
    np.add.at(total, c["first"], c["force_on_first"])
    np.add.at(total, c["second"], -c["force_on_first"])
    np.add.at(total, w["particle"], w["force_on_particle"])
    scale = np.abs(c["normal_force"]).max()
    assert np.abs(total - sim.forces).max() <= 1e-9 * scale
    for wall in sim.walls:
        mine = w["wall"] == wall.index
        assert np.array(wall.force) == pytest.approx(-w["force_on_particle"][mine].sum(axis=0), abs=1e-9 * scale)
        assert wall.contacts == int(mine.sum())
    assert np.all(c["first"] < c["second"]) and np.all(c["overlap"] > 0)


def test_bond_states_and_the_bond_list():
    # A bonded pair pulled apart at +-u: the bond's normal force is -k_n A (d - d0) (tension
    # negative), in the list (a copy) and in the structured view (no copy) alike; a weak bond at
    # rest (its spheres touching: a bonded contact) pulled the same way breaks in tension.
    R, u, kn = 1e-3, 0.05, 4.75e14
    A = math.pi * (0.5 * R) ** 2
    sim = crushlab.Simulation()
    sim.add_material(E=E, nu=NU, density=RHO)
    sim.add_sphere((0, 0, 0), R, velocity=(-u, 0, 0))
    sim.add_sphere((2 * R, 0, 0), R, velocity=(u, 0, 0))
    sim.add_sphere((6 * R, 0, 0), R)
    sim.add_sphere((8 * R - 5e-8, 0, 0), R)
    sim.add_bond(0, 1, normal_stiffness=kn, shear_stiffness=kn / 2)
    sim.add_bond(2, 3, normal_stiffness=kn, shear_stiffness=kn / 2, tensile_strength=1e5)
    sim.set_time_step(1e-8, "test")
    states = sim.bond_states
    assert states.dtype.names == ("normal_force", "shear_force", "twist", "bending") and not states.flags.writeable
    sim.run(steps=50)
    x = sim.positions
    stretch = x[1, 0] - x[0, 0] - 2 * R
    b = sim.bonds()
    assert b.units["normal_force"] == "N" and b.units["normal_stiffness"] == "Pa/m" and len(b) == 2
    assert b["normal_force"][0] == pytest.approx(-kn * A * stretch, rel=1e-9)
    assert states["normal_force"][0] == b["normal_force"][0]  # the view follows the run
    assert b["radius"][0] == pytest.approx(0.5 * R) and b["tensile_strength"][0] == math.inf
    assert list(b["failure"]) == [0, 0]
    c = sim.contacts()
    touching = list(zip(c["first"], c["second"]))
    assert (2, 3) in touching and c["bonded"][touching.index((2, 3))]  # the bonded pair touches
    sim.velocities = np.array([[-u, 0, 0], [u, 0, 0], [-u, 0, 0], [u, 0, 0]])  # now pull both apart
    sim.run(steps=2000)
    b = sim.bonds()
    assert list(b["failure"]) == [0, 1] and list(sim.bond_failures) == [0, 1]


def test_servo_wall_holds_its_stress():
    # A sphere between a fixed base and a stress-controlled top wall, no gravity: the engine's servo
    # brings the top to F = sigma A; both walls carry F, each overlap is Hertz's for F, and a new
    # target is followed (a stress path set between runs).
    R, A = 1e-3, 1e-6
    sim = crushlab.Simulation(local_damping=0.7)
    sim.add_material(E=E, nu=NU, density=RHO)
    sim.add_sphere((0, 0, R), R)
    base = sim.add_wall((0, 0, 0), (0, 0, 1), name="base")
    top = sim.add_wall((0, 0, 2 * R), (0, 0, -1), name="top")
    assert not top.servo
    top.set_servo(target_stress=1e7, area=A, max_speed=0.05)
    assert top.servo and top.target_stress == 1e7 and top.area == A and top.relaxation == 0.5
    sim.set_time_step(1e-7, "test")
    for target in (1e7, 4e6):
        top.target_stress = target
        sim.run(steps=20000)
        F = target * A
        assert top.stress == pytest.approx(target, rel=1e-4)
        assert top.force[2] == pytest.approx(F, rel=1e-4) and base.force[2] == pytest.approx(-F, rel=1e-4)
        assert np.all(sim.wall_contacts()["overlap"] == pytest.approx(hertz_overlap(E_WALL, R, F), rel=1e-4))
        assert top.stiffness_sum > 0
    top.stop_servo()
    assert not top.servo and top.velocity == (0, 0, 0)
    z = top.point[2]
    sim.run(steps=100)
    assert top.point[2] == z
    top.point = (0, 0, z + 1e-6)  # wall motion by hand: the contact follows
    sim.run(steps=1)
    assert top.force[2] < F
    for bad in (dict(target_stress=1e6, area=0.0, max_speed=0.1), dict(target_stress=1e6, area=A, max_speed=-1.0),
                dict(target_stress=math.nan, area=A, max_speed=0.1), dict(target_stress=1e6, area=A, max_speed=0.1, relaxation=1.0)):
        with pytest.raises(ValueError, match="Wall.set_servo: need"):
            top.set_servo(**bad)
    with pytest.raises(ValueError, match="must be > 0"):
        top.area = -1.0
    with pytest.raises(ValueError, match="expected 3 numbers"):
        top.point = (0, 0)
    assert sim.wall("top").index == top.index and [w.name for w in sim.walls] == ["base", "top"]
    with pytest.raises(KeyError, match="no wall named 'side'"):
        sim.wall("side")


def test_finite_wall():
    # A rectangle of 2 mm x 2 mm at the origin: a sphere above it rests on it, one beside it falls by.
    R = 0.5e-3
    sim = crushlab.Simulation(gravity=(0, 0, -9.81))
    sim.add_material(E=E, nu=NU, density=RHO)
    sim.add_sphere((0, 0, R), R)
    sim.add_sphere((3e-3, 0, R), R)
    w = sim.add_wall((0, 0, 0), (0, 0, 1), size=(2e-3, 2e-3), axis_u=(1, 0, 0))
    assert w.finite
    with pytest.raises(ValueError, match="needs axis_u"):
        sim.add_wall((0, 0, 0), (0, 0, 1), size=(1, 1))
    with pytest.raises(ValueError, match="only for finite walls"):
        sim.add_wall((0, 0, 0), (0, 0, 1), axis_u=(1, 0, 0))
    with pytest.raises(ValueError, match="size must be 2 lengths > 0"):
        sim.add_wall((0, 0, 0), (0, 0, 1), size=(1, 0), axis_u=(1, 0, 0))
    sim.set_time_step(1e-7, "test")
    sim.run(steps=20000)
    assert list(sim.wall_contacts()["particle"]) == [0]
    assert sim.positions[1, 2] == pytest.approx(R - 0.5 * 9.81 * sim.time ** 2, rel=1e-9)  # in free fall
    assert sim.positions[0, 2] == pytest.approx(R - hertz_overlap(E_WALL, R, sphere_mass(R) * 9.81), rel=1e-6)


def test_spinning_clump_is_a_rigid_body():
    # Two spheres (mass m, radius R) at +-d on x, moving as a rigid rotation w about z, made one
    # clump: its angular velocity is L / I_zz = 2 m d^2 w / (2 (2/5 m R^2 + m d^2)) (the members do
    # not spin), its mass 2m; under gravity its centre falls as -g t^2/2 while it spins at that rate,
    # the members staying at +-d. Released, the spheres fly apart along their tangents.
    R, d, w, g = 1e-3, 1.5e-3, 200.0, 9.81
    m = sphere_mass(R)
    sim = crushlab.Simulation(gravity=(0, 0, -g))
    sim.add_material(E=E, nu=NU, density=RHO)
    sim.add_sphere((-d, 0, 0), R, velocity=(0, -w * d, 0))
    sim.add_sphere((d, 0, 0), R, velocity=(0, w * d, 0))
    sim.add_sphere((0, 5e-3, 0), R)  # a free sphere, not in it
    assert sim.add_clump([0, 1]) == 0 and sim.clump_count == 1
    assert list(sim.clump_of) == [0, 0, -1]
    omega = w * d * d / (0.4 * R * R + d * d)
    assert sim.clump_masses[0] == pytest.approx(2 * m, rel=1e-12)
    assert sim.clump_angular_velocities[0] == pytest.approx([0, 0, omega], rel=1e-9, abs=1e-9)
    dt, steps = 1e-6, 2000
    sim.set_time_step(dt, "test")
    sim.run(steps=steps)
    t = sim.time
    X = sim.clump_positions[0]
    assert X == pytest.approx([0, 0, -0.5 * g * t * t], rel=1e-9, abs=1e-12)
    assert sim.clump_velocities[0] == pytest.approx([0, 0, -g * t], rel=1e-9, abs=1e-12)
    phi = omega * t
    assert sim.positions[1] - X == pytest.approx([d * math.cos(phi), d * math.sin(phi), 0], rel=1e-6, abs=1e-9)
    assert np.linalg.norm(sim.positions[1] - sim.positions[0]) == pytest.approx(2 * d, rel=1e-12)
    assert sim.clump_forces[0] == pytest.approx([0, 0, -2 * m * g], rel=1e-12)
    # released: the members at the body's velocity plus w x r, then apart at 2 w d along the tangent
    sim.release_clump(0)
    assert list(sim.clump_of) == [-1, -1, -1] and sim.clump_masses[0] == 0
    r1 = sim.positions[1] - X
    assert sim.velocities[1] == pytest.approx(np.array([0, 0, -g * t]) + np.cross([0, 0, omega], r1), rel=1e-9, abs=1e-12)
    tau = 1000 * dt
    sim.run(steps=1000)
    assert np.linalg.norm(sim.positions[1] - sim.positions[0]) == pytest.approx(math.hypot(2 * d, 2 * omega * d * tau), rel=1e-9)
    with pytest.raises(ValueError, match="released already"):
        sim.release_clump(0)


def test_members_of_one_clump_have_no_contact():
    sim = crushlab.Simulation()
    sim.add_material(E=E, nu=NU, density=RHO)
    sim.add_sphere((0, 0, 0), 1e-3)
    sim.add_sphere((1.2e-3, 0, 0), 1e-3)  # deep overlap: one body
    sim.add_clump([0, 1])
    sim.set_time_step(1e-8, "test")
    sim.run(steps=10)
    assert len(sim.contacts()) == 0
    assert np.all(sim.clump_velocities == 0)


def test_bad_clumps_are_refused():
    sim = crushlab.Simulation()
    sim.add_material(E=E, nu=NU, density=RHO)
    for k in range(3):
        sim.add_sphere((3e-3 * k, 0, 0), 1e-3)
    with pytest.raises(ValueError, match="no members"):
        sim.add_clump([])
    with pytest.raises(ValueError, match="sphere 5 is not one of the 3 spheres"):
        sim.add_clump([0, 5])
    with pytest.raises(ValueError, match="sphere 0 is already in a clump"):
        sim.add_clump([0, 0])
    sim.add_clump([0, 1])
    with pytest.raises(ValueError, match="sphere 1 is already in a clump"):
        sim.add_clump([1, 2])
    with pytest.raises(TypeError):
        sim.add_clump("01")
    with pytest.raises(ValueError, match="not one of the 1 clumps"):
        sim.release_clump(3)
    _ = sim.clump_positions  # a view freezes the set-up
    with pytest.raises(RuntimeError, match="frozen"):
        sim.add_clump([2])


def test_lists_are_copies_that_outlive_the_simulation():
    sim = crushlab.Simulation()
    sim.add_material(E=E, nu=NU, density=RHO)
    sim.add_sphere((0, 0, 0), 1e-3)
    sim.add_sphere((2e-3 - 1e-6, 0, 0), 1e-3)
    sim.set_time_step(1e-8, "test")
    sim.run(steps=1)
    c, ids = sim.contacts(), sim.ids
    assert ids.base is sim and list(ids) == [0, 1] and not ids.flags.writeable
    before = c["normal_force"].copy()
    sim.run(steps=100)
    assert np.array_equal(c["normal_force"], before)  # a copy: the run does not change it
    del sim
    assert c["normal_force"][0] > 0 and list(ids) == [0, 1]
