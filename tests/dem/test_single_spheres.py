"""Scenes of single spheres: the fused body pass, and sphere centre velocities.

* A scene whose every body is one sphere at its centroid takes ``move_single_spheres``
  (gather, translation, spin, placement and guards in one pass); it must reproduce the
  separate stages bit for bit.
* The contact kernels read each sphere centre's velocity, refreshed when the bodies move;
  a velocity set from Python between two runs must reach the contacts at the next step.
* A single sphere's orientation is advanced only when tracked (off by default, as in PFC);
  tracked, it turns by omega t; untracked or not, the motion is the same to the bit.
* The body pass after the gather is vectorised (checked on the compiled code).
"""

import re

import llvmlite.binding as llvm
import numpy as np
import pytest
from numba import njit
from scenes import add_closed_box

from rockshear.dem.clump import ClumpTemplate
from rockshear.dem.contact import series_stiffness
from rockshear.dem.engine import Simulation
from rockshear.dem.integrate import _advance_single_spheres, single_sphere_arrays
from rockshear.dem.noalias import NoAliasCompiler
from rockshear.dem.scene import Scene
from rockshear.protocol.templates import default_templates

RHO = 2650.0
RADIUS = 0.01
HALF = 0.05


def sphere_gas(n=40, seed=5):
    """n spheres of random sizes, velocities and spins in a closed frictional box."""
    rng = np.random.default_rng(seed)
    scene = Scene((-HALF - 0.01,) * 3, (HALF + 0.01,) * 3)
    add_closed_box(scene, HALF, friction=0.4)
    lattice = np.linspace(-HALF + 1.5 * RADIUS, HALF - 1.5 * RADIUS, 4)
    sites = np.array(np.meshgrid(lattice, lattice, lattice)).reshape(3, -1).T
    for site in sites[rng.permutation(len(sites))[:n]]:
        scene.add_sphere(
            site + rng.uniform(-1e-3, 1e-3, 3),
            RADIUS * rng.uniform(0.8, 1.2),
            RHO,
            normal_stiffness=1e7,
            friction=0.5,
            velocity=rng.normal(0.0, 0.5, 3),
            angular_velocity=rng.normal(0.0, 20.0, 3),
        )
    return scene


def run_both_ways(scene, steps, **options):
    runs = []
    for fused in (True, False):
        sim = Simulation(scene, **options)
        assert sim.params.single_spheres
        sim.params = sim.params._replace(single_spheres=fused)
        sim.set_wall_velocity(0, (0.0, 0.0, 0.02))  # the floor rises: wall work too
        sim.run(steps)
        runs.append(sim)
    return runs


@pytest.mark.parametrize("track", [False, True])
def test_fused_pass_reproduces_the_separate_stages_bit_for_bit(track):
    fused, staged = run_both_ways(
        sphere_gas(),
        30_000,
        local_damping=0.3,
        damp_gravity=False,
        viscous_damping=0.1,
        track_sphere_orientation=track,
    )
    assert fused.contact_count()[0] > 5 and fused.contact_count()[1] > 5
    assert fused.n_rebuilds > 1
    for group in ("bodies", "spheres"):
        a, b = getattr(fused, group), getattr(staged, group)
        for field in a._fields:
            assert np.array_equal(getattr(a, field), getattr(b, field)), f"{group}.{field}"
    assert np.array_equal(fused.accumulators, staged.accumulators)
    assert fused.energy() == staged.energy()


def test_fused_pass_reports_a_body_leaving_the_domain_like_the_stages():
    scene = Scene((-0.05,) * 3, (0.05,) * 3)
    scene.add_sphere((0.0, 0.0, 0.0), RADIUS, RHO)
    scene.add_sphere((0.03, 0.0, 0.0), RADIUS, RHO, velocity=(50.0, 0.0, 0.0))
    messages = []
    for fused in (True, False):
        sim = Simulation(scene, gravity=(0.0, 0.0, 0.0))
        sim.params = sim.params._replace(single_spheres=fused)
        with pytest.raises(RuntimeError, match="body 1") as failure:
            sim.run(10_000)
        messages.append(str(failure.value))
    assert "left the simulation domain" in messages[0]
    assert messages[0] == messages[1]


def test_only_scenes_of_centred_single_spheres_take_the_fused_pass():
    spheres = Scene((-0.1,) * 3, (0.1,) * 3)
    spheres.add_sphere((0.0, 0.0, 0.0), RADIUS, RHO)
    # a one-member clump template is a sphere too (its centroid is exactly its centre)
    spheres.add_template(ClumpTemplate("ball", np.array([[0.2, -0.1, 0.3]]), np.array([0.5])))
    spheres.add_clump("ball", (0.05, 0.0, 0.0), 1e-6, RHO)
    assert Simulation(spheres).params.single_spheres

    mixed = Scene((-0.1,) * 3, (0.1,) * 3)
    template = default_templates()[0]
    mixed.add_template(template)
    mixed.add_sphere((0.0, 0.0, 0.0), RADIUS, RHO)
    mixed.add_clump(template.name, (0.05, 0.0, 0.0), 1e-5, RHO)
    assert not Simulation(mixed).params.single_spheres


def test_velocity_set_between_runs_reaches_the_contact_at_the_next_step():
    # a sphere resting on a frictional floor is given a sliding velocity from Python: the
    # first step's shear force must be -ks v dt (stale centre velocities would give zero)
    scene = Scene((-0.05, -0.05, -0.01), (0.05, 0.05, 0.05))
    scene.add_wall((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), 0.05, 0.05, friction=0.5)
    scene.add_sphere((0.0, 0.0, RADIUS - 1e-6), RADIUS, RHO, friction=0.5)
    sim = Simulation(scene, local_damping=0.0)
    sim.run(1)
    assert sim.wall_contacts.normal_force[0] > 0.0
    v = 1e-3
    sim.bodies.velocity[0] = (v, 0.0, 0.0)
    sim.run(1)
    ks = series_stiffness(1e8, 1e9)
    assert sim.wall_contacts.shear_force[0, 0] == pytest.approx(-ks * v * sim.dt, rel=1e-9)


def test_tracked_orientation_of_a_spinning_sphere_turns_by_omega_t():
    omega, axis = 30.0, np.array([2.0, -1.0, 2.0]) / 3.0
    scene = Scene((-0.05,) * 3, (0.05,) * 3)
    scene.add_sphere((0.0, 0.0, 0.0), RADIUS, RHO, angular_velocity=omega * axis)
    sim = Simulation(scene, gravity=(0.0, 0.0, 0.0), track_sphere_orientation=True)
    sim.run(20_000)
    q = sim.bodies.quaternion[0]
    # q = (cos(a/2), sin(a/2) axis) with a = omega t; the first-order update turns each step
    # by 2 atan(omega dt / 2), i.e. a relative error (omega dt)^2 / 12 ~ 1e-9 here
    angle = omega * sim.time
    expected = np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis])
    np.testing.assert_allclose(q, expected, atol=1e-8)


def test_untracked_orientation_stays_put_and_changes_no_motion():
    runs = []
    for track in (False, True):
        sim = Simulation(sphere_gas(), local_damping=0.3, track_sphere_orientation=track)
        sim.run(20_000)
        runs.append(sim)
    untracked, tracked = runs
    assert np.array_equal(untracked.bodies.quaternion[:, 0], np.ones(40))
    assert not np.array_equal(tracked.bodies.quaternion, untracked.bodies.quaternion)
    # a sphere's orientation enters no force: the motion is the same to the bit
    for field in ("position", "velocity", "angular_momentum", "angular_velocity"):
        assert np.array_equal(getattr(untracked.bodies, field), getattr(tracked.bodies, field))


@pytest.mark.skipif(
    not llvm.get_host_cpu_features().get("avx2", False), reason="needs a CPU with AVX2"
)
def test_single_sphere_body_pass_is_compiled_to_vector_arithmetic():
    """Losing the vectorisation (a value running across bodies, an index LLVM cannot prove
    in range) slows the step by a twentieth without failing any physics test."""
    sim = Simulation(sphere_gas())
    sim.run(1)
    # a fresh compilation of the loop (the cached one carries no assembly)
    loop = njit(error_model="numpy", pipeline_class=NoAliasCompiler)(
        _advance_single_spheres.py_func
    )
    p = sim.params
    loop(
        *single_sphere_arrays(sim.bodies, sim.spheres),
        p.dt,
        p.local_damping,
        p.gravity,
        (p.damp_gravity, p.domain_lo, p.domain_hi),
        0,
        sim.bodies.mass.shape[0],
    )
    assembly = loop.inspect_asm(loop.signatures[0])
    # 4 lanes in ymm with AVX2, 8 in zmm where LLVM takes AVX-512 (Zen 4 and 5)
    assert re.search(r"vmulpd\s+[^\n]*[yz]mm", assembly), "the body pass is not vectorised"
