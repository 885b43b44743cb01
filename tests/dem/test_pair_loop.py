"""The vectorised pair force loop agrees with the contact law applied pair by pair.

The loop is written without branches on the contact state (every listed pair computes a
force, an open one keeps zeros) so that LLVM runs it four pairs at a time. These tests hold
it to a plain per-pair reference of the same law: touching pairs, pairs that have just
opened (their shear spring's energy and last dashpot work are booked), pairs that stay
apart, with spin, friction and a dashpot. They also check the pieces around it: the
first excessive overlap is the one reported, the energy sums, the contacts' column-major
layout (kept through growth and checkpoints) and that the loop really is vectorised.
"""

import math
import re

import llvmlite.binding as llvm
import numpy as np
import pytest
from numba import njit
from scenes import add_closed_box

from rockshear.dem import state as S
from rockshear.dem.contact import (
    _pair_force_loop,
    coulomb_shear_force,
    linear_normal_force,
    pair_loop_arrays,
    sphere_sphere_forces,
    turn_into_tangent_plane,
)
from rockshear.dem.engine import Simulation, SimulationError
from rockshear.dem.noalias import NoAliasCompiler
from rockshear.dem.reductions import ordered_sum
from rockshear.dem.scene import Scene

RHO = 2650.0
RADIUS = 0.01
NO_GRAVITY = (0.0, 0.0, 0.0)


def _packed_spheres(seed, beta=0.2):
    """64 spheres of mixed sizes squeezed into a tight box, run a little so that contacts
    carry shear history, then jostled: some contacts open, some close, some stay."""
    rng = np.random.default_rng(seed)
    scene = Scene((-0.1,) * 3, (0.1,) * 3)
    side = 4
    for k in range(side**3):
        index = np.array([k % side, (k // side) % side, k // side**2], float)
        centre = (index - 1.5) * 2.0 * RADIUS + rng.normal(0, 0.02 * RADIUS, 3)
        scene.add_sphere(centre, RADIUS * rng.uniform(0.97, 1.03), RHO, friction=0.5)
    add_closed_box(scene, 4.0 * RADIUS)
    sim = Simulation(scene, gravity=NO_GRAVITY, viscous_damping=beta)
    sim.bodies.velocity[:] = rng.normal(0, 0.05, sim.bodies.velocity.shape)
    sim.run(300)
    assert sim.counters[S.N_PAIRS] > 100
    # jostle: positions by up to 1 % of a radius, fresh velocities and spins
    sim.spheres.position[:] += rng.uniform(-0.01, 0.01, sim.spheres.position.shape) * RADIUS
    sim.spheres.velocity[:] = rng.normal(0, 0.1, sim.spheres.velocity.shape)
    sim.bodies.angular_velocity[:] = rng.normal(0, 20.0, sim.bodies.angular_velocity.shape)
    return sim


def _reference(sim, p):
    """The contact law for pair p alone, from the state before the force loop: (force on i,
    moments on i and j about their centres, shear force, normal force, dashpot force,
    normal velocity, friction work, viscous work)."""
    pairs, x, r = sim.pairs, sim.spheres.position, sim.spheres.radius
    dt, beta = sim.params.dt, sim.params.viscous_damping
    i, j = pairs.first[p], pairs.second[p]
    fs = pairs.shear_force[p].copy()
    old_dashpot, old_vn = pairs.dashpot_force[p], pairs.normal_velocity[p]
    ks, kn = pairs.shear_stiffness[p], pairs.normal_stiffness[p]
    d = x[i] - x[j]
    distance = math.sqrt(d @ d)
    zero = np.zeros(3)
    if distance >= r[i] + r[j]:  # apart: an opening pair loses its shear spring's energy
        friction = fs @ fs / (2 * ks)
        viscous = -old_dashpot * old_vn * dt if beta > 0 else 0.0
        return zero, zero, zero, zero, 0.0, 0.0, old_vn, friction, viscous
    n = d / distance
    overlap = r[i] + r[j] - distance
    arm_i, arm_j = r[i] - overlap / 2, r[j] - overlap / 2
    w = sim.bodies.angular_velocity
    bi, bj = sim.spheres.body[i], sim.spheres.body[j]
    v = (
        sim.spheres.velocity[i]
        - sim.spheres.velocity[j]
        - np.cross(arm_i * w[bi] + arm_j * w[bj], n)
    )
    vn = v @ n
    m_i, m_j = sim.bodies.mass[bi], sim.bodies.mass[bj]
    dashpot = 2 * beta * math.sqrt(m_i * m_j / (m_i + m_j) * kn)
    elastic, fn = linear_normal_force(overlap, kn, vn, dashpot)
    twist = 0.5 * ((w[bi] + w[bj]) @ n) * dt
    turned = turn_into_tangent_plane(*fs, *n, twist)
    *shear, slip = coulomb_shear_force(*turned, *(v - vn * n), ks, dt, pairs.friction[p] * elastic)
    shear = np.array(shear)
    moment = np.cross(n, shear)
    viscous = -old_dashpot * 0.5 * (old_vn + vn) * dt if beta > 0 else 0.0
    return (
        fn * n + shear,
        -arm_i * moment,
        -arm_j * moment,
        shear,
        fn,
        fn - elastic,
        vn,
        slip,
        viscous,
    )


@pytest.mark.parametrize("seed, beta", [(1, 0.2), (2, 0.0), (3, 0.5)])
def test_pair_loop_agrees_with_the_contact_law_pair_by_pair(seed, beta):
    sim = _packed_spheres(seed, beta=beta)
    pairs = sim.pairs
    n = int(sim.counters[S.N_PAIRS])
    expected = [_reference(sim, p) for p in range(n)]
    touching_before = pairs.normal_force[:n] > 0
    sim.accumulators[:] = 0.0  # this call's dissipation alone, without earlier round-off
    bad = sphere_sphere_forces(sim.bodies, sim.spheres, pairs, n, sim.params, sim.accumulators)
    assert bad == -1
    c = pairs.first.shape[0]
    states = {"touching": 0, "opened": 0, "apart": 0}
    for p, (force, t_i, t_j, shear, fn, dashpot, vn, _, _) in enumerate(expected):
        states["touching" if fn > 0 else "opened" if touching_before[p] else "apart"] += 1
        scale = max(1e-12, np.abs(force).max())
        np.testing.assert_allclose(pairs.force[p], force, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(pairs.slot_force[p], force, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(pairs.slot_force[c + p], -force, rtol=0, atol=1e-12 * scale)
        moment_scale = max(1e-15, RADIUS * scale)
        np.testing.assert_allclose(pairs.slot_torque[p], t_i, rtol=0, atol=1e-12 * moment_scale)
        np.testing.assert_allclose(pairs.slot_torque[c + p], t_j, rtol=0, atol=1e-12 * moment_scale)
        np.testing.assert_allclose(pairs.shear_force[p], shear, rtol=0, atol=1e-12 * scale)
        assert pairs.normal_force[p] == pytest.approx(fn, rel=1e-12, abs=1e-12 * scale)
        if beta > 0:
            assert pairs.dashpot_force[p] == pytest.approx(dashpot, rel=1e-9, abs=1e-12 * scale)
            assert pairs.normal_velocity[p] == pytest.approx(vn, rel=1e-12, abs=1e-15)
    # the scene must exercise every state of a pair
    assert min(states.values()) > 0, states
    friction = math.fsum(e[7] for e in expected)
    viscous = math.fsum(e[8] for e in expected)
    assert sim.accumulators[S.FRICTION_DISSIPATION] == (
        pytest.approx(friction, rel=1e-12, abs=1e-20)
    )
    assert sim.accumulators[S.VISCOUS_DISSIPATION] == (pytest.approx(viscous, rel=1e-12, abs=1e-20))


def test_the_first_excessive_overlap_in_list_order_is_reported():
    scene = Scene((-0.1,) * 3, (0.1,) * 3)
    scene.add_sphere((-0.05, 0.0, 0.0), RADIUS, RHO)
    scene.add_sphere((-0.05 + 1.9 * RADIUS, 0.0, 0.0), RADIUS, RHO)  # overlap 0.1 r: fine
    scene.add_sphere((0.05, 0.0, 0.0), RADIUS, RHO)
    scene.add_sphere((0.05 + 1.3 * RADIUS, 0.0, 0.0), RADIUS, RHO)  # 0.7 r: excessive
    scene.add_sphere((0.05, 0.05, 0.0), RADIUS, RHO)
    scene.add_sphere((0.05, 0.05 + 1.2 * RADIUS, 0.0), RADIUS, RHO)  # 0.8 r: also excessive
    sim = Simulation(scene, gravity=NO_GRAVITY)
    with pytest.raises(SimulationError, match=r"body 2.*overlap with body 3"):
        sim.run(1)


@pytest.mark.parametrize("n", [0, 1, 3, 4, 5, 8, 13, 1001])
def test_ordered_sum_is_the_sum_of_the_first_n_values(n):
    values = np.random.default_rng(n).normal(size=n + 7)
    assert ordered_sum(values, n) == pytest.approx(math.fsum(values[:n]), rel=1e-13, abs=1e-15)


def _column_major(pairs):
    return all(getattr(pairs, f).flags.f_contiguous for f in S.PAIR_COLUMN_MAJOR)


def test_pair_vectors_stay_column_major_through_growth_and_checkpoints():
    sim = _packed_spheres(4)
    assert _column_major(sim.pairs)
    grown = S.grow_pair_contacts(sim.pairs, sim.spheres.radius.shape[0], 4000, 10)
    assert _column_major(grown)
    saved = sim.state_arrays()
    assert not saved["pairs.shear_force"].flags.f_contiguous  # copies come back row-major
    sim.restore_state(saved)
    assert _column_major(sim.pairs)
    np.testing.assert_array_equal(sim.pairs.shear_force, saved["pairs.shear_force"])


def _host_has_avx2():
    return llvm.get_host_cpu_features().get("avx2", False)


@pytest.mark.skipif(not _host_has_avx2(), reason="needs a CPU with AVX2 gathers")
def test_pair_loop_is_compiled_to_vector_gathers():
    """Losing the vectorisation (an aliasing array, a 2-D layout, a branch LLVM cannot
    if-convert, or a cost model that prices gathers out: rockshear.dem.target) costs a
    third of the step without failing any physics test."""
    sim = _packed_spheres(5)
    # a fresh compilation of the loop (the cached one carries no assembly)
    loop = njit(error_model="numpy", pipeline_class=NoAliasCompiler)(_pair_force_loop.py_func)
    params = sim.params
    loop(
        *pair_loop_arrays(sim.bodies, sim.spheres, sim.pairs),
        params.dt,
        params.viscous_damping,
        params.max_overlap_ratio,
        0,
        int(sim.counters[S.N_PAIRS]),
    )
    assembly = loop.inspect_asm(loop.signatures[0])
    # 4 lanes in ymm with AVX2, 8 in zmm where LLVM takes AVX-512 (Zen 4 and 5)
    assert re.search(r"vgather\w+\s+[^\n]*[yz]mm", assembly), "the pair loop is not vectorised"
