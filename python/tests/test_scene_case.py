"""crushlab.Simulation.from_case: a scene case (`crushlab run`'s) read and set up by the CLI's own
code, stepped from Python — the same numbers as the CLI's run, the case's overrides, clumps and
walls of the case, and the CLI's messages for bad cases."""
import math
import os

import h5py
import numpy as np
import pytest

import crushlab
from conftest import SOURCE, cli, cli_error

SCENE = """name = "py_scene"
[simulation]
duration = 2e-4
time_step = 1e-7
gravity = [0.0, 0.0, -9.81]
local_damping = 0.2
threads = 1
[[material]]
name = "glass"
young_modulus = 70e9
poisson_ratio = 0.25
density = 2500.0
friction = 0.3
[[wall]]  # the walls, then the particles (any order of tables)
normal = [0.0, 0.0, 1.0]
point = [0.0, 0.0, 0.0]
name = "base"
friction = 0.3
[[wall]]
normal = [-1.0, 0.0, 0.0]
point = [2.0e-3, 0.0, 0.0]
name = "x_max"
[[particle]]
material = "glass"
position = [1e-3, 1e-3, 0.5e-3]
radius = 0.5e-3
velocity = [0.1, 0.0, 0.0]
[[particle_fill]]
material = "glass"
box_min = [0.0, 0.0, 1.0e-3]
box_max = [2.0e-3, 2.0e-3, 4.0e-3]
count = 12
radius_min = 0.2e-3
radius_max = 0.3e-3
velocity = [0.0, 0.0, -0.5]
[output]
directory = "results/py_scene"
interval = 500
"""


@pytest.fixture()
def scene_file(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(SCENE)
    return path


def test_same_numbers_as_the_cli_run(scene_file, tmp_path):
    # the case run by `crushlab run` (the binary) and by Simulation.from_case + run(until=duration):
    # one set-up code, one engine — the final state is bit for bit the same, particle by particle.
    out = tmp_path / "cli_run"
    rc, _, err = cli("run", scene_file, "--output", out, "--quiet")
    assert rc == 0, err
    sim = crushlab.Simulation.from_case(scene_file)
    assert sim.scene["name"] == "py_scene" and sim.scene["duration"] == 2e-4 and sim.scene["threads"] == 1
    assert sim.time_step == 1e-7 and sim.time_step_reason == "fixed: simulation.time_step"
    assert [w.name for w in sim.walls] == ["base", "x_max"] and sim.wall("x_max").normal == (-1.0, 0.0, 0.0)
    assert len(sim) == 13 and sorted(sim.ids) == list(range(13))  # plain balls: sorted in space, ids kept
    sim.run(until=sim.scene["duration"])
    with h5py.File(out / "results.h5", "r") as f:
        final_id = f["final/id"][()]
        final_x, final_v = f["final/position"][()], f["final/velocity"][()]
        steps = f["series/step"][()]
    assert sim.step_count == int(steps[-1]) == 2000
    row = np.argsort(sim.ids)  # the rows in the case's order
    assert np.array_equal(final_id, sim.ids[row])
    assert np.array_equal(final_x, sim.positions[row])
    assert np.array_equal(final_v, sim.velocities[row])
    assert len(sim.wall_contacts()) > 0  # it came down on the base


def test_overrides_of_a_case_apply(scene_file):
    case = crushlab.Case.load(scene_file).set("simulation.gravity", [0.0, 0.0, -1.0]).set("simulation.time_step", 5e-8)
    sim = crushlab.Simulation.from_case(case)
    assert sim.time_step == 5e-8
    free = np.argsort(sim.ids)[0]  # [[particle]] 0: alone at the start
    assert sim.forces[free] == pytest.approx([0, 0, -1.0 * sim.masses[free]], rel=1e-12)


def test_clumps_bonds_and_finite_walls_of_a_case():
    # scene_full.toml: every key of a scene case, among them a [[grain]] made a clump and a finite wall
    sim = crushlab.Simulation.from_case(os.path.join(SOURCE, "tests/cases_full/scene_full.toml"))
    assert sim.clump_count == 1
    members = np.flatnonzero(sim.clump_of == 0)
    assert len(members) > 10 and list(sim.ids) == list(range(len(sim)))  # with clumps: not sorted
    assert sim.clump_masses[0] == pytest.approx(sim.masses[members].sum(), rel=1e-12)
    assert sim.clump_positions[0] == pytest.approx(
        (sim.masses[members, None] * sim.positions[members]).sum(axis=0) / sim.masses[members].sum(), rel=1e-9)
    base = sim.wall("base")
    assert base.finite and base.velocity == (0, 0, 0)
    assert len(sim.bonds()) > 0 and np.all(sim.bonds()["failure"] == 0)
    sim.run(steps=100)
    assert sim.step_count == 100


def test_bad_cases_raise_the_cli_message(tmp_path):
    bad = os.path.join(SOURCE, "tests/cases_bad/bad_contact_law.toml")
    with pytest.raises(crushlab.CaseError) as info:
        crushlab.Simulation.from_case(bad)
    assert str(info.value) == cli_error("run", bad)
    missing = str(tmp_path / "none.toml")
    with pytest.raises(crushlab.CaseError) as info:
        crushlab.Simulation.from_case(missing)
    assert str(info.value) == cli_error("run", missing)
    crush = os.path.join(SOURCE, "tests/cases_crush/short_2mm.toml")
    with pytest.raises(crushlab.CaseError, match="from_case takes a scene case .* this is a crush case"):
        crushlab.Simulation.from_case(crush)
    with pytest.raises(ValueError, match="threads must be >= 0"):
        crushlab.Simulation.from_case(os.path.join(SOURCE, "tests/cases_full/scene_full.toml"), threads=-1)


def test_from_case_is_frozen_and_scene_is_none_by_hand(scene_file):
    sim = crushlab.Simulation.from_case(scene_file)
    with pytest.raises(RuntimeError, match="frozen"):
        sim.add_sphere((0, 0, 1), 1e-3)
    assert crushlab.Simulation().scene is None
    assert math.isfinite(sim.positions.sum())
