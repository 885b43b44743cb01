"""Rigid-body motion of clumps against analytic mechanics and conservation laws (SI units).

* a block on an incline sticks below the friction angle and slides with a = g (sin - mu cos)
  above it,
* a torque-free asymmetric clump keeps its angular momentum and kinetic energy,
* a symmetric top precesses in its body frame at (I3 - I1) / I1 w3,
* the energy budget of a settling assembly closes,
* the step loop is deterministic, and its guards and the scene's input checks fire with
  messages that name the cause,
* the rotation loop is vectorised (checked on the compiled code).
"""

import math
import re

import llvmlite.binding as llvm
import numpy as np
import pytest
from numba import njit

from rockshear.dem.clump import scale_clump
from rockshear.dem.contact import series_stiffness
from rockshear.dem.engine import Simulation, SimulationError
from rockshear.dem.integrate import _rotation_loop
from rockshear.dem.noalias import NoAliasCompiler
from rockshear.dem.scene import Scene
from rockshear.dem.vector import matrix_from_quaternion, random_rotation
from rockshear.protocol.templates import default_templates

RHO = 2650.0  # kg/m^3
RADIUS = 0.01  # m, radius of the volume-equivalent sphere
VOLUME = 4.0 / 3.0 * math.pi * RADIUS**3
G = 9.81  # m/s^2
NO_GRAVITY = (0.0, 0.0, 0.0)
TEMPLATES = {t.name: t for t in default_templates()}


def scene_with_templates(lo, hi, *names):
    scene = Scene(lo, hi)
    for name in names or TEMPLATES:
        scene.add_template(TEMPLATES[name])
    return scene


# --- block on an incline --------------------------------------------------------------------


def flat_block_on_incline(angle, mu):
    """The 'flat' clump lying on its four members on a horizontal wall, gravity tilted by
    ``angle`` towards +x (same mechanics as a tilted wall). The clump starts at rest at
    the normal equilibrium overlap m g cos(angle) / (4 Kn), so no bounce is excited.
    No local damping: it would act on the sliding acceleration."""
    flat = scale_clump(TEMPLATES["flat"], VOLUME, RHO)
    r = float(flat.radii[0])
    kn = series_stiffness(1e8, 1e9)
    overlap = flat.mass * G * math.cos(angle) / (4.0 * kn)
    scene = scene_with_templates((-0.05, -0.05, -0.01), (0.05, 0.05, 0.05), "flat")
    scene.add_clump("flat", (-0.03, 0.0, r - overlap), VOLUME, RHO, friction=mu)
    scene.add_wall((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), 0.05, 0.05, friction=mu)
    gravity = (G * math.sin(angle), 0.0, -G * math.cos(angle))
    return Simulation(scene, gravity=gravity, local_damping=0.0)


def slope_track(sim, n_samples=100, steps=250):
    x0 = sim.bodies.position[0, 0]
    t, x = [], []
    for _ in range(n_samples):
        sim.run(steps)
        t.append(sim.time)
        x.append(sim.bodies.position[0, 0] - x0)
    return np.array(t), np.array(x)


def test_block_below_friction_angle_sticks_on_incline():
    mu = 0.3
    angle = math.radians(12.0)  # tan 12 deg = 0.21 < mu
    sim = flat_block_on_incline(angle, mu)
    t, x = slope_track(sim)
    # the only motion is the elastic shear deflection m g sin / Ks_total ~ 6e-11 m (plus its
    # undamped ringing); 1e-8 m over 40 ms is 1e-6 of the block size, while a block whose
    # friction failed would slide at up to g sin = 2 m/s^2, i.e. 1.6 mm in that time
    assert np.abs(x).max() < 1e-8
    assert sim.contact_count() == (0, 4)
    # held by friction: on average the wall carries the weight's slope component. The
    # shear springs ring undamped (period ~ 20 steps, amplitude ~ the load itself), so
    # average over 4000 steps: the leftover of a partial period is < 20 / 4000 of it
    weight = sim.bodies.mass[0] * G
    load = []
    for _ in range(4000):
        sim.run(1)
        load.append(sim.walls.force[0, 0])  # force of the block on the wall, +x downhill
    assert np.mean(load) == pytest.approx(weight * math.sin(angle), rel=1e-2)
    assert max(load) <= mu * weight * math.cos(angle) * (1.0 + 1e-9)  # never above the cap


def test_block_above_friction_angle_slides_with_g_sin_minus_mu_cos():
    mu = 0.3
    angle = math.radians(25.0)  # tan 25 deg = 0.47 > mu
    sim = flat_block_on_incline(angle, mu)
    t, x = slope_track(sim)
    expected = G * (math.sin(angle) - mu * math.cos(angle))
    # fit x(t) = x0 + v0 t + a t^2 / 2 over the second half (after the sub-micrometre
    # sticking transient of the shear springs)
    half = len(t) // 2
    acceleration = 2.0 * np.polyfit(t[half:], x[half:], 2)[0]
    # brief asks for ~2 %; the linear law with a constant Coulomb force gives a parabola
    # exactly, and the leapfrog integrates constant acceleration exactly
    assert acceleration == pytest.approx(expected, rel=2e-2)
    assert sim.contact_count() == (0, 4)  # slides flat, does not tip or bounce off
    e = sim.energy()
    assert e["friction_dissipation"] > 0.0
    # work of gravity = kinetic energy + friction loss (no damping here)
    assert abs(e["relative_balance_error"]) < 1e-3


# --- torque-free rotation ---------------------------------------------------------------------


# automatic time step, with the safety factor pinned so that the drifts quoted below
# (which scale with dt) stay reproducible if the engine's default changes
SAFETY = 0.3


def spinning_clump(name, omega_world, rotation=None, domain=0.05):
    scene = scene_with_templates((-domain,) * 3, (domain,) * 3, name)
    scene.add_clump(name, (0.0, 0.0, 0.0), VOLUME, RHO, rotation=rotation)
    sim = Simulation(scene, gravity=NO_GRAVITY, local_damping=0.0, time_step_safety=SAFETY)
    # set the spin through the state (L is the integrated variable)
    r = matrix_from_quaternion(sim.bodies.quaternion[0])
    inertia = sim.bodies.principal_inertia[0]
    omega_world = np.asarray(omega_world, dtype=np.float64)
    sim.bodies.angular_velocity[0] = omega_world
    sim.bodies.angular_momentum[0] = r @ (inertia * (r.T @ omega_world))
    return sim


def rotation_observables(sim):
    """(L from (q, omega), L stored, kinetic energy from (q, L), engine's kinetic energy)."""
    r = matrix_from_quaternion(sim.bodies.quaternion[0])
    inertia = sim.bodies.principal_inertia[0]
    omega = sim.bodies.angular_velocity[0]
    stored = sim.bodies.angular_momentum[0].copy()
    from_omega = r @ (inertia * (r.T @ omega))
    body = r.T @ stored
    energy = 0.5 * float(np.sum(body * body / inertia))
    return from_omega, stored, energy, sim.energy()["kinetic_rotational"]


OMEGA = 20.0 * np.array([1.0, 0.7, -0.4]) / np.linalg.norm([1.0, 0.7, -0.4])  # rad/s


@pytest.fixture(scope="module")
def torque_free_run():
    """'bent' (three distinct moments), spinning off its principal axes, 1e5 steps."""
    sim = spinning_clump("bent", OMEGA, rotation=random_rotation(np.random.default_rng(1)))
    inertia = sim.bodies.principal_inertia[0]
    assert min(np.diff(inertia)) > 0.1 * inertia[0]  # genuinely asymmetric
    first = rotation_observables(sim)
    history = []
    for _ in range(100):
        sim.run(1000)
        history.append(rotation_observables(sim))
    return sim, first, history


def test_torque_free_clump_angular_momentum_from_orientation_and_spin_is_conserved(
    torque_free_run,
):
    _, (l0, _, _, _), history = torque_free_run
    drift = max(np.linalg.norm(lw - l0) / np.linalg.norm(l0) for lw, _, _, _ in history)
    assert drift < 1e-6  # requirement; measured 1.5e-15


def test_torque_free_clump_keeps_its_rotational_kinetic_energy(torque_free_run):
    _, (_, _, e0, e0_engine), history = torque_free_run
    drift = max(abs(e - e0) / e0 for _, _, e, _ in history)
    drift_engine = max(abs(e - e0_engine) / e0_engine for _, _, _, e in history)
    assert drift < 1e-6  # requirement; measured 1.0e-13
    assert drift_engine < 1e-6


def symmetric_top_run():
    """'flat' has a four-fold symmetry axis, so I1 = I2 (to 1e-14) < I3. Spun at
    w_body = (10, 0, 100) rad/s, sampled every 500 steps for 1e5 steps: (times, body-frame
    angular velocities, inertia)."""
    scene = scene_with_templates((-0.05,) * 3, (0.05,) * 3, "flat")
    scene.add_clump("flat", (0.0, 0.0, 0.0), VOLUME, RHO)
    probe = Simulation(scene, gravity=NO_GRAVITY, local_damping=0.0)
    inertia = probe.bodies.principal_inertia[0]
    r = matrix_from_quaternion(probe.bodies.quaternion[0])
    sim = spinning_clump("flat", r @ SPIN_BODY)
    times, body = [], []
    for _ in range(200):
        sim.run(500)
        r = matrix_from_quaternion(sim.bodies.quaternion[0])
        times.append(sim.time)
        body.append((r.T @ sim.bodies.angular_momentum[0]) / inertia)
    return np.array(times), np.array(body), inertia


SPIN_BODY = np.array([10.0, 0.0, 100.0])  # rad/s, body frame


def test_symmetric_top_precesses_in_body_frame_at_delta_i_over_i_times_w3():
    """Euler's equations with I1 = I2: the body-frame (w1, w2) turns at
    Omega = (I3 - I1) / I1 w3."""
    times, body, inertia = symmetric_top_run()
    assert inertia[1] == pytest.approx(inertia[0], rel=1e-12)
    omega_rate = (inertia[2] - inertia[0]) / inertia[0] * SPIN_BODY[2]
    phases = np.unwrap(np.arctan2(body[:, 1], body[:, 0]))
    measured = np.polyfit(times, phases, 1)[0]
    assert abs(phases[-1] - phases[0]) / (2.0 * math.pi) > 2.0  # several precession periods
    # requirement 1e-3; measured 1.5e-8
    assert measured == pytest.approx(omega_rate, rel=1e-3)


def test_symmetric_top_keeps_its_spin_about_the_symmetry_axis():
    _, body, _ = symmetric_top_run()
    # the integrator is to conserve what Euler's equations conserve, to 1e-6 like L
    np.testing.assert_allclose(body[:, 2], SPIN_BODY[2], rtol=1e-6)
    np.testing.assert_allclose(np.hypot(body[:, 0], body[:, 1]), SPIN_BODY[0], rtol=1e-5)


# --- energy budget of a settling assembly -----------------------------------------------------


def settling_box(n_clumps=100, seed=3, kn=1e7):
    """n clumps of the four default shapes, random sizes (+-20 % volume) and orientations,
    on a lattice that leaves every body clear of the others and of the walls, in a box of
    five walls (floor and four sides). kn = 1e7 N/m (walls 10x stiffer) keeps dt at a few us."""
    rng = np.random.default_rng(seed)
    names = list(TEMPLATES)
    bound = max(
        float(np.max(np.linalg.norm(c.offsets, axis=1) + c.radii))
        for c in (scale_clump(TEMPLATES[n], 1.2 * VOLUME, RHO) for n in names)
    )
    spacing = 2.1 * bound
    per_side = 5
    half = per_side * spacing / 2
    layers = math.ceil(n_clumps / per_side**2)
    height = layers * spacing
    scene = scene_with_templates((-half - 0.01, -half - 0.01, -0.01), (half + 0.01,) * 2 + (0.2,))
    hz = height / 2 + 0.01
    for centre, normal, axis, hu, hv in [
        ((0, 0, 0), (0, 0, 1), (1, 0, 0), half, half),
        ((-half, 0, hz), (1, 0, 0), (0, 1, 0), half, hz),
        ((half, 0, hz), (-1, 0, 0), (0, 1, 0), half, hz),
        ((0, -half, hz), (0, 1, 0), (0, 0, 1), hz, half),
        ((0, half, hz), (0, -1, 0), (0, 0, 1), hz, half),
    ]:
        scene.add_wall(centre, normal, axis, hu, hv, friction=0.6, normal_stiffness=10 * kn)
    k = 0
    for layer in range(layers):
        for i in range(per_side):
            for j in range(per_side):
                if k == n_clumps:
                    break
                scene.add_clump(
                    names[k % len(names)],
                    (
                        -half + (i + 0.5) * spacing,
                        -half + (j + 0.5) * spacing,
                        (layer + 0.5) * spacing,
                    ),
                    VOLUME * rng.uniform(0.8, 1.2),
                    RHO,
                    rotation=random_rotation(rng),
                    friction=0.6,
                    normal_stiffness=kn,
                    velocity=rng.normal(0.0, 0.1, 3),
                )
                k += 1
    return scene


def test_energy_balance_closes_while_clumps_settle_in_a_box():
    sim = Simulation(settling_box(), local_damping=0.7)
    errors = []
    for _ in range(40):
        sim.run(10_000)
        e = sim.energy()
        errors.append(e["relative_balance_error"])
        kinetic = e["kinetic_translational"] + e["kinetic_rotational"]
        if kinetic < 1e-3 * e["gravity_work"]:
            break
    else:
        raise AssertionError(f"not at rest after {sim.time:.3f} s: {e}")
    n_pairs, n_walls = sim.contact_count()
    assert n_pairs > 50 and n_walls > 25  # a pile resting on the floor
    # requirement 1 %; measured 3e-4 (leapfrog's half-step kinetic energy and the
    # mid-step damping power are consistent to O(dt))
    assert max(abs(x) for x in errors) < 1e-2
    assert e["friction_dissipation"] > 0.0
    assert e["local_damping_dissipation"] > 0.0
    assert e["gravity_work"] > 0.0
    # almost all of the released potential energy was dissipated
    dissipated = e["friction_dissipation"] + e["local_damping_dissipation"]
    assert dissipated > 0.95 * e["gravity_work"]


def sphere_on_floor(overlap):
    """One sphere of RADIUS on a frictionless floor wall at z = 0, overlapping it by
    ``overlap`` (m), at rest."""
    scene = Scene((-0.05, -0.05, -0.01), (0.05, 0.05, 0.5))
    scene.add_wall((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), 0.05, 0.05)
    scene.add_sphere((0.0, 0.0, RADIUS - overlap), RADIUS, RHO)
    return scene


def test_energy_budget_counts_the_strain_of_initial_overlaps():
    overlap = 1e-4  # 1 % of the radius
    scene = sphere_on_floor(overlap)
    critical = Simulation(scene, gravity=NO_GRAVITY).critical_dt
    sim = Simulation(scene, dt=critical / 50, gravity=NO_GRAVITY, local_damping=0.0)
    sim.run(2_000)  # pushed off within ~80 steps, then flying free
    e = sim.energy()
    stiffness = series_stiffness(1e8, 1e9)
    # the physics is right: the spring's energy became kinetic energy (the leapfrog's
    # start-up error is O((w dt)^2) = 4e-4 at dt = critical / 50)
    assert e["kinetic_translational"] == pytest.approx(0.5 * stiffness * overlap**2, rel=1e-3)
    assert abs(e["relative_balance_error"]) < 1e-3


# --- determinism ----------------------------------------------------------------------------


def test_same_scene_twice_gives_bit_identical_trajectories():
    runs = []
    for _ in range(2):
        sim = Simulation(settling_box(n_clumps=30, seed=11), local_damping=0.7)
        sim.run(30_000)
        runs.append(sim)
    a, b = runs
    assert a.contact_count()[1] > 0
    assert np.array_equal(a.bodies.position, b.bodies.position)
    assert np.array_equal(a.bodies.quaternion, b.bodies.quaternion)
    assert np.array_equal(a.bodies.angular_momentum, b.bodies.angular_momentum)
    assert np.array_equal(a.counters, b.counters)
    n = a.counters[0]
    assert np.array_equal(a.pairs.force[:n], b.pairs.force[:n])
    assert np.array_equal(a.walls.force, b.walls.force)
    assert a.energy() == b.energy()


# --- guards of the step loop ----------------------------------------------------------------


def one_sphere(position=(0.0, 0.0, 0.0), velocity=(0.0, 0.0, 0.0)):
    scene = Scene((-0.05,) * 3, (0.05,) * 3)
    scene.add_sphere(position, RADIUS, RHO, velocity=velocity)
    return scene


def test_time_step_at_the_stability_bound_is_refused():
    scene = one_sphere()
    critical = Simulation(scene).critical_dt
    # the bound of one body on one contact, 2 sqrt(m / K), is marginal: refused
    with pytest.raises(ValueError, match="stable bound"):
        Simulation(scene, dt=2.0 * critical)
    with pytest.raises(ValueError, match="time_step_safety must be in"):
        Simulation(scene, time_step_safety=2.0)
    assert Simulation(scene, dt=1.99 * critical).dt == pytest.approx(1.99 * critical)


def test_one_contact_rings_at_the_leapfrog_amplitude_near_the_stability_bound():
    """A sphere on a floor, no damping, at 1.9 x the critical step (set by the sphere's
    rotation, so its bounce sees w dt = 1.9 sqrt(0.4) = 1.2): the leapfrog's oscillation
    about the rest overlap has the discrete amplitude a / sqrt(1 - (w dt / 2)^2) for a
    start at rest a from it (1.25 a here, against a for the exact motion)."""
    stiffness = series_stiffness(1e8, 1e9)
    mass = RHO * 4.0 / 3.0 * np.pi * RADIUS**3
    rest = mass * G / stiffness
    # 0.2 x rest from it: the sphere never leaves the floor
    scene = sphere_on_floor(1.2 * rest)
    critical = Simulation(scene).critical_dt
    sim = Simulation(scene, dt=1.9 * critical, local_damping=0.0)
    w_dt = sim.dt * np.sqrt(stiffness / mass)
    assert w_dt == pytest.approx(1.9 * np.sqrt(0.4), rel=1e-6)
    overlaps = []
    for _ in range(2000):
        sim.run(1)
        overlaps.append(RADIUS - float(sim.bodies.position[0, 2]))
    amplitude = 0.2 * rest / np.sqrt(1.0 - (w_dt / 2.0) ** 2)
    swing = np.abs(np.array(overlaps) - rest)
    assert swing.max() == pytest.approx(amplitude, rel=0.02)


def test_body_leaving_the_domain_stops_the_run_naming_step_and_body():
    sim = Simulation(one_sphere(position=(0.04, 0.0, 0.0), velocity=(10.0, 0.0, 0.0)))
    with pytest.raises(SimulationError, match=r"step \d+.*body 0.*left the simulation domain"):
        sim.run(100_000)
    # 1 cm at 10 m/s
    assert sim.time == pytest.approx(0.01 / 10.0, abs=2 * sim.dt)


def test_non_finite_state_stops_the_run():
    sim = Simulation(one_sphere())
    sim.run(10)
    sim.bodies.velocity[0, 1] = np.nan
    with pytest.raises(SimulationError, match="not finite"):
        sim.run(10)


def test_interpenetrating_spheres_stop_the_run_with_an_overlap_error():
    scene = Scene((-0.05,) * 3, (0.05,) * 3)
    scene.add_sphere((0.0, 0.0, 0.0), RADIUS, RHO)
    scene.add_sphere((1.2 * RADIUS, 0.0, 0.0), RADIUS, RHO)  # overlap 0.8 r > 0.5 r
    sim = Simulation(scene, gravity=NO_GRAVITY)
    with pytest.raises(SimulationError, match=r"step \d+.*body 0.*overlap with body 1"):
        sim.run(1)


@pytest.mark.parametrize(
    "build, field",
    [
        (lambda s: s.add_sphere((0, 0, 0), -0.01, RHO), "radius"),
        (lambda s: s.add_sphere((0, 0, 0), 0.0, RHO), "radius"),
        (lambda s: s.add_sphere((0, 0, 0), 0.01, 0.0), "density"),
        (lambda s: s.add_clump("flat", (0, 0, 0), VOLUME, 0.0), "density"),
        (lambda s: s.add_clump("flat", (0, 0, 0), 0.0, RHO), "volume"),
        (lambda s: s.add_clump("cube", (0, 0, 0), VOLUME, RHO), "unknown template 'cube'"),
        (lambda s: s.add_wall((0, 0, 0), (0, 0, 2), (1, 0, 0), 0.1, 0.1), "normal"),
        (lambda s: s.add_wall((0, 0, 0), (0, 0, 1), (0, 1, 1), 0.1, 0.1), "axis_u"),
        (lambda s: s.add_wall((0, 0, 0), (0, 0, 1), (1, 0, 0), -0.1, 0.1), "half_u"),
        (lambda s: s.add_sphere((0, 0, 0), 0.01, RHO, friction=-0.1), "friction"),
        (lambda s: s.add_sphere((0, 0, 0), 0.01, RHO, normal_stiffness=0.0), "normal_stiffness"),
    ],
)
def test_invalid_scene_input_is_refused_naming_the_field(build, field):
    scene = scene_with_templates((-1, -1, -1), (1, 1, 1), "flat")
    with pytest.raises(ValueError, match=field):
        build(scene)


@pytest.mark.skipif(
    not llvm.get_host_cpu_features().get("avx2", False), reason="needs a CPU with AVX2"
)
def test_rotation_loop_is_compiled_to_vector_arithmetic():
    """Losing the vectorisation of the rotation (a branch LLVM cannot if-convert, an index
    it cannot prove in range) slows a clump step by a tenth without failing a physics test."""
    scene = scene_with_templates((-0.1,) * 3, (0.1,) * 3, "angular")
    scene.add_clump("angular", (0.0, 0.0, 0.0), VOLUME, RHO)
    scene.add_sphere((0.05, 0.0, 0.0), RADIUS, RHO)  # a single sphere takes the other path
    sim = Simulation(scene, gravity=NO_GRAVITY)
    b = sim.bodies
    # a fresh compilation of the loop (the cached one carries no assembly)
    loop = njit(error_model="numpy", pipeline_class=NoAliasCompiler)(_rotation_loop.py_func)
    loop(
        b.torque.reshape(-1),
        b.quaternion.reshape(-1),
        b.angular_momentum.reshape(-1),
        b.angular_velocity.reshape(-1),
        b.principal_inertia.reshape(-1),
        b.rotation_loss,
        b.first_sphere.view(np.uint64),
        sim.dt,
        0.7,
        0,
        b.mass.shape[0],
    )
    assembly = loop.inspect_asm(loop.signatures[0])
    # 4 lanes in ymm with AVX2, 8 in zmm where LLVM takes AVX-512 (Zen 4 and 5)
    assert re.search(r"vmulpd\s+[^\n]*[yz]mm", assembly), "the rotation loop is not vectorised"


def test_scale_bodies_scales_mass_as_f_cubed_inertia_as_f_to_the_fifth_and_keeps_spin():
    """Radius expansion at constant density: a clump scaled by f has f^3 its mass and f^5 its
    principal inertia, its members f times their radius and offset; omega = I^-1 L is kept."""
    from rockshear.dem.clump import ClumpTemplate
    from rockshear.dem.engine import Simulation
    from rockshear.dem.scene import Scene

    scene = Scene(np.full(3, -1.0), np.full(3, 1.0))
    scene.add_template(ClumpTemplate("pair", np.array([[0, 0, 0], [0.8, 0, 0.1]]), np.ones(2)))
    scene.add_clump("pair", (0.0, 0.0, 0.0), 1e-4, 2650.0)
    sim = Simulation(scene, gravity=(0.0, 0.0, 0.0))
    sim.bodies.angular_momentum[0] = sim.bodies.principal_inertia[0] * (1.0, 2.0, 3.0)
    mass, inertia = sim.bodies.mass.copy(), sim.bodies.principal_inertia.copy()
    radius, offset = sim.spheres.radius.copy(), sim.spheres.offset.copy()
    spin = sim.bodies.angular_momentum[0] / sim.bodies.principal_inertia[0]
    sim.scale_bodies(1.25)
    np.testing.assert_allclose(sim.bodies.mass, mass * 1.25**3, rtol=1e-14)
    np.testing.assert_allclose(sim.bodies.principal_inertia, inertia * 1.25**5, rtol=1e-14)
    np.testing.assert_allclose(sim.spheres.radius, radius * 1.25, rtol=1e-14)
    np.testing.assert_allclose(sim.spheres.offset, offset * 1.25, rtol=1e-14)
    np.testing.assert_allclose(
        sim.bodies.angular_momentum[0] / sim.bodies.principal_inertia[0], spin, rtol=1e-14
    )
    with pytest.raises(ValueError, match="factor must be positive"):
        sim.scale_bodies(0.0)
