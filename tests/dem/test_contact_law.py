"""The linear contact law against closed-form results (SI units throughout).

Every test compares an engine measurement with an analytic value of the linear spring
(-dashpot) model documented in ``rockshear.dem.contact``:

* springs in series  K = k1 k2 / (k1 + k2),
* normal impact of two spheres: a half period of the harmonic oscillator of the reduced
  mass, duration pi sqrt(m_eff / K), restitution 1 without damping and, with the normal
  dashpot c = 2 beta sqrt(m_eff K) and no tension, the restitution of the damped oscillator
  cut off where the contact force vanishes,
* static overlap m g / K of a sphere resting on a wall,
* the incremental shear spring  dFs = -Ks du  capped by Coulomb  |Fs| <= mu Fn,
* Newton's third law for the force and the moment gathered onto bodies and walls.
"""

import math

import numpy as np
import pytest
from scenes import add_closed_box

from rockshear.dem import state as S
from rockshear.dem.clump import scale_clump
from rockshear.dem.contact import series_stiffness
from rockshear.dem.engine import Simulation
from rockshear.dem.scene import Scene
from rockshear.dem.vector import matrix_from_quaternion
from rockshear.protocol.templates import default_templates

RHO = 2650.0  # kg/m^3, rock
RADIUS = 0.01  # m
G = 9.81  # m/s^2
KN_SPHERE = 1e8  # N/m, engine default for bodies
KN_WALL = 1e9  # N/m, engine default for walls
NO_GRAVITY = (0.0, 0.0, 0.0)


def template(name):
    return next(t for t in default_templates() if t.name == name)


# --- series stiffness ---------------------------------------------------------------------


def test_series_stiffness_of_two_equal_springs_is_half_and_ball_wall_is_k1k2_over_sum():
    # exact arithmetic on these inputs: 1e16 / 2e8 and 1e17 / 1.1e9 (round-off only)
    assert series_stiffness(1e8, 1e8) == pytest.approx(5e7, rel=1e-15)
    assert series_stiffness(1e8, 1e9) == pytest.approx(1e9 / 11.0, rel=1e-15)
    assert series_stiffness(1e8, 1e9) == pytest.approx(9.0909e7, rel=1e-5)
    # symmetric in its arguments
    assert series_stiffness(3e7, 2e9) == series_stiffness(2e9, 3e7)


# --- normal impact of two spheres ---------------------------------------------------------


def two_sphere_impact(viscous_damping, dt_fraction, approach_speed=0.5):
    """Head-on collision of two equal spheres, no gravity, no local damping.

    Returns (contact duration counted in steps x dt, analytic undamped duration,
    restitution |v_rel after| / |v_rel before|).
    """
    gap = 0.2 * RADIUS
    scene = Scene((-0.1, -0.1, -0.1), (0.1, 0.1, 0.1))
    half = 0.5 * approach_speed
    scene.add_sphere((-RADIUS - gap / 2, 0.0, 0.0), RADIUS, RHO, velocity=(half, 0.0, 0.0))
    scene.add_sphere((RADIUS + gap / 2, 0.0, 0.0), RADIUS, RHO, velocity=(-half, 0.0, 0.0))
    critical = Simulation(scene, gravity=NO_GRAVITY, local_damping=0.0).critical_dt
    sim = Simulation(
        scene,
        dt=dt_fraction * critical,
        gravity=NO_GRAVITY,
        local_damping=0.0,
        viscous_damping=viscous_damping,
    )
    mass = sim.bodies.mass[0]
    m_eff = mass * mass / (2.0 * mass)
    stiffness = series_stiffness(KN_SPHERE, KN_SPHERE)
    duration = math.pi * math.sqrt(m_eff / stiffness)
    in_contact = 0
    for _ in range(100_000):
        sim.run(1)
        touching = sim.counters[S.N_PAIRS] > 0 and sim.pairs.normal_force[0] > 0.0
        if touching:
            in_contact += 1
        elif in_contact:
            break
    else:
        raise AssertionError("the spheres never separated")
    sim.run(10)  # free flight after the contact: velocities are constant
    v_after = sim.bodies.velocity[1, 0] - sim.bodies.velocity[0, 0]
    return in_contact * sim.dt, duration, v_after / approach_speed, sim.dt


def test_two_sphere_impact_lasts_pi_sqrt_meff_over_k_and_restitutes_fully():
    measured, expected, restitution, dt = two_sphere_impact(0.0, dt_fraction=1.0 / 200.0)
    # the count of steps in contact resolves the duration to +-1 step; allow 2 steps
    # (about 700 steps per contact, so 0.3 %); the leapfrog's own period error is
    # (omega dt)^2 / 24 ~ 1e-6, far below that
    assert measured == pytest.approx(expected, abs=2.0 * dt)
    # no dissipation: the rebound speed equals the approach speed; leapfrog is symplectic,
    # the energy error of switching the spring on/off inside a step is O((omega dt)^2)
    # ~ 1e-5 here, so 1e-3 is a comfortable bound
    assert restitution == pytest.approx(1.0, abs=1e-3)


def test_two_sphere_impact_at_one_fiftieth_of_critical_step_still_restitutes_fully():
    measured, expected, restitution, dt = two_sphere_impact(0.0, dt_fraction=1.0 / 50.0)
    assert measured == pytest.approx(expected, abs=2.0 * dt)  # 2 of ~175 steps
    assert restitution == pytest.approx(1.0, abs=1e-3)


def no_tension_restitution(beta):
    """Restitution of the linear spring-dashpot when the force may not turn attractive.

    x(t) = v0/w e^{-g t} sin(w t), g = beta w0, w = w0 sqrt(1 - beta^2); the contact force
    -m x'' vanishes (and the bodies separate) at w t_e = pi - atan(2 g w / (w^2 - g^2)),
    e = -x'(t_e) / v0 (Schwager & Poeschel, Phys. Rev. E 2007), valid for beta < 1/sqrt 2.
    """
    w = math.sqrt(1.0 - beta * beta)
    phase = math.pi - math.atan(2.0 * beta * w / (w * w - beta * beta))
    return -math.exp(-beta / w * phase) * (math.cos(phase) - beta / w * math.sin(phase))


@pytest.mark.parametrize("beta", [0.05, 0.1, 0.3])
def test_viscous_normal_dashpot_restitution_matches_damped_oscillator(beta):
    _, _, restitution, _ = two_sphere_impact(beta, dt_fraction=1.0 / 200.0)
    textbook = math.exp(-beta * math.pi / math.sqrt(1.0 - beta * beta))
    assert restitution < 1.0
    # The engine clips the normal force at zero (no tension), so the contact ends where the
    # force vanishes, before the overlap closes: the exact value of that model is
    # no_tension_restitution; with 700 steps per contact the discretisation error is
    # ~ 3e-4 (measured), so 0.2 % is a real check.
    assert restitution == pytest.approx(no_tension_restitution(beta), rel=2e-3)
    # The textbook exp(-beta pi / sqrt(1 - beta^2)) ignores the clipping: it is low by 0.5 %
    # at beta = 0.05 and 2.1 % at beta = 0.1 (closed forms above); 3 % holds for beta <= 0.1.
    if beta <= 0.1:
        assert restitution == pytest.approx(textbook, rel=3e-2)
        assert restitution > textbook  # clipping removes the attractive tail: less loss


def sphere_hitting_floor(viscous_damping, velocity, friction=0.5):
    """A sphere flying at ``velocity`` onto a frictional floor, no gravity, no local damping,
    automatic time step at 0.3 of the critical one (the safety factor pinned: the dashpot
    bookkeeping error quoted below scales with dt)."""
    scene = Scene((-0.5, -0.5, -0.5), (0.5, 0.5, 0.5))
    scene.add_wall((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), 0.5, 0.5, friction=friction)
    scene.add_sphere((0.0, 0.0, 1.02 * RADIUS), RADIUS, RHO, velocity=velocity, friction=friction)
    return Simulation(
        scene,
        gravity=NO_GRAVITY,
        local_damping=0.0,
        viscous_damping=viscous_damping,
        time_step_safety=0.3,
    )


def test_oblique_damped_impact_leaves_no_force_behind():
    """The dashpot clips the normal force to zero before the spheres part (no tension) while
    the shear spring still holds a force; once apart, nothing may act on the body."""
    sim = sphere_hitting_floor(0.3, velocity=(0.5, 0.0, -0.5))
    sim.run(300)  # contact lasts ~10 steps; the sphere is ~1 mm above the floor by now
    assert sim.bodies.velocity[0, 2] > 0.0 and sim.energy()["friction_dissipation"] > 0.0
    v, w = sim.bodies.velocity.copy(), sim.bodies.angular_velocity.copy()
    sim.run(100)
    assert np.array_equal(sim.bodies.force, np.zeros((1, 3)))
    assert np.array_equal(sim.bodies.torque, np.zeros((1, 3)))
    assert np.array_equal(sim.walls.force, np.zeros((1, 3)))
    assert np.array_equal(sim.bodies.velocity, v)  # free flight
    assert np.array_equal(sim.bodies.angular_velocity, w)


def test_dashpot_dissipation_closes_the_energy_budget_of_a_damped_impact():
    sim = sphere_hitting_floor(0.3, velocity=(0.0, 0.0, -0.5), friction=0.0)
    sim.run(300)  # bounced off
    e = sim.energy()
    lost = 0.5 * sim.bodies.mass[0] * 0.5**2 - e["kinetic_translational"]
    assert lost > 0.3 * 0.5 * sim.bodies.mass[0] * 0.5**2  # a strongly damped impact
    # the 1 % requirement; measured 0.44 % (2.2 % at safety 0.5, 0.07 % at 0.1: second order)
    assert abs(e["relative_balance_error"]) < 1e-2
    assert e["viscous_damping_dissipation"] == pytest.approx(lost, rel=1e-2)


# --- static overlap -------------------------------------------------------------------------


def test_sphere_resting_on_wall_settles_at_overlap_m_g_over_series_stiffness():
    scene = Scene((-0.05, -0.05, -0.01), (0.05, 0.05, 0.05))
    scene.add_wall((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), 0.05, 0.05)
    scene.add_sphere((0.0, 0.0, 1.01 * RADIUS), RADIUS, RHO)
    sim = Simulation(scene, local_damping=0.7, damp_gravity=True)
    sim.run(20_000)  # drop of 0.1 mm and settling: at rest after ~6000 steps
    stiffness = series_stiffness(KN_SPHERE, KN_WALL)
    assert stiffness == pytest.approx(9.0909e7, rel=1e-5)
    weight = sim.bodies.mass[0] * G
    overlap = RADIUS - sim.bodies.position[0, 2]  # wall plane at z = 0
    # static equilibrium of a linear spring is exact in the scheme; the overlap (1.2 nm) is
    # read from a position of 1e-2 m carrying ~2e-18 m round-off: 1e-3 is generous
    assert overlap == pytest.approx(weight / stiffness, rel=1e-3)
    assert sim.walls.force[0, 2] == pytest.approx(-weight, rel=1e-6)
    assert abs(sim.bodies.velocity[0, 2]) < 1e-9


# --- tangential spring and Coulomb cap ----------------------------------------------------


def test_shear_force_grows_as_ks_du_then_caps_at_mu_m_g():
    """A flat clump (four coplanar members) on a frictional base wall, kept from being
    carried along by a frictionless stop wall; the base is then dragged slowly sideways.

    The relative tangential displacement du_i of each contact is taken from rigid-body
    kinematics of the material point that was at the contact (the clump tilts under the
    couple of the base friction and the stop: ignoring the tilt would be 50 % off).
    Elastic law: sum_i Fs_i = Ks sum_i du_i = Ks_total <du>, Ks_total = 4 Ks; once every
    contact slips, Fs = mu sum Fn = mu m g (the stop is frictionless).
    """
    mu = 0.5
    volume = 4.0 / 3.0 * math.pi * RADIUS**3
    flat = template("flat")
    clump = scale_clump(flat, volume, RHO)
    r = float(clump.radii[0])
    reach_x = float(np.max(np.abs(flat.centres[:, 0] - flat.centres[:, 0].mean()))) * clump.scale
    scene = Scene((-0.05, -0.05, -0.01), (0.05, 0.05, 0.05))
    scene.add_template(flat)
    # rotation None: the template plane is the world xy plane, all four members at z = r
    scene.add_clump("flat", (0.0, 0.0, r), volume, RHO, friction=0.6)
    scene.add_wall((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), 0.05, 0.05, friction=mu)
    scene.add_wall(
        (reach_x + r, 0.0, r), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0), 0.05, 0.05, friction=0.0
    )
    sim = Simulation(scene, local_damping=0.7)
    sim.run(20_000)  # settle on the base
    weight = sim.bodies.mass[0] * G
    contacts = sim.wall_contacts
    n = sim.counters[S.N_WALL_PAIRS]
    base = [k for k in range(n) if contacts.wall[k] == 0 and contacts.normal_force[k] > 0.0]
    assert len(base) == 4
    # at rest: the residual of the damped settling is ~2e-9 of the weight
    assert contacts.normal_force[base].sum() == pytest.approx(weight, rel=1e-6)
    ks = series_stiffness(KN_SPHERE, KN_WALL)
    ks_total = 4.0 * ks
    x0 = sim.bodies.position[0].copy()
    r0 = matrix_from_quaternion(sim.bodies.quaternion[0])
    wall0 = sim.walls.centre[0].copy()
    points = contacts.point[base].copy()
    # full slip needs ~5e-10 m of base travel; at 1e-8 m/s a step moves the base 2e-14 m,
    # so the one-step timing offset between body and wall updates is < 1e-3 of du in the
    # checked window, and the loading is quasi-static (the clump's contact period is 5 us)
    speed = 1e-8
    sim.set_wall_velocity(0, (speed, 0.0, 0.0))
    elastic = []
    for _ in range(60):
        sim.run(1000)
        turn = matrix_from_quaternion(sim.bodies.quaternion[0]) @ r0.T
        moved = sim.bodies.position[0] + (points - x0) @ turn.T - points
        du = moved[:, 0] - (sim.walls.centre[0, 0] - wall0[0])
        fs = -sim.walls.force[0, 0]  # force of the base on the clump along x
        if 0.2 * mu * weight < fs < 0.5 * mu * weight:  # before the lightest contact slips
            elastic.append((fs, -ks * du.sum(), -ks_total * du.mean()))
            # each contact's stored spring force is -Ks du_i of its own contact
            np.testing.assert_allclose(contacts.shear_force[base, 0], -ks * du, rtol=2e-3)
    assert len(elastic) >= 3
    fs, predicted, predicted_total = np.array(elastic).T
    # tolerance 2e-3: the wall's step is counted one step ahead of the body's (< 1e-3 of du
    # here, see above); position round-off is ~1e-7 of du
    np.testing.assert_allclose(fs, predicted, rtol=2e-3)
    np.testing.assert_allclose(fs, predicted_total, rtol=2e-3)
    # by now (6e-10 m of travel) every contact slips: Coulomb plateau mu sum Fn = mu m g;
    # the clump is held at rest, so sum Fn = m g up to its quasi-static inertia (< 1e-6)
    assert -sim.walls.force[0, 0] == pytest.approx(mu * weight, rel=1e-2)
    assert np.allclose(
        np.abs(contacts.shear_force[base, 0]), mu * contacts.normal_force[base], rtol=1e-9
    )
    sim.run(10_000)  # keeps sliding at the cap
    assert -sim.walls.force[0, 0] == pytest.approx(mu * weight, rel=1e-2)
    assert sim.energy()["friction_dissipation"] > 0.0


# --- Newton's third law ---------------------------------------------------------------------


def closed_box_of_spheres(seed=7, n_side=3, n_layers=3):
    """27 spheres squeezed into a closed box (radii a few % above half the spacing)."""
    rng = np.random.default_rng(seed)
    half = 0.025
    scene = Scene((-0.04, -0.04, -0.04), (0.04, 0.04, 0.04))
    add_closed_box(scene, half, friction=0.4)
    spacing = 2 * half / n_side
    for i in range(n_side):
        for j in range(n_side):
            for k in range(n_layers):
                position = np.array(
                    [
                        -half + (i + 0.5) * spacing,
                        -half + (j + 0.5) * spacing,
                        -half + (k + 0.5) * spacing,
                    ]
                )
                position += rng.uniform(-0.02, 0.02, 3) * spacing
                scene.add_sphere(
                    position,
                    rng.uniform(0.5, 0.53) * spacing,
                    RHO,
                    velocity=rng.normal(0.0, 0.3, 3),
                    angular_velocity=rng.normal(0.0, 30.0, 3),
                )
    return scene


def test_contact_forces_obey_newtons_third_law_in_a_closed_box():
    sim = Simulation(closed_box_of_spheres(), local_damping=0.2)
    sim.run(3_000)
    position = sim.bodies.position.copy()  # the forces of the next step act at these
    sim.run(1)
    n_pairs, n_walls = sim.contact_count()
    assert n_pairs >= 10 and n_walls >= 4, "the packing must be in contact to test anything"
    gravity = np.asarray(sim.params.gravity)
    weight = sim.bodies.mass[:, None] * gravity
    # forces: sum_b F_b = sum_b m_b g - sum_w (force of the particles on wall w)
    residual = sim.bodies.force.sum(axis=0) - weight.sum(axis=0) + sim.walls.force.sum(axis=0)
    n = sim.counters[S.N_PAIRS]
    scale = np.abs(sim.pairs.force[:n]).sum() + np.abs(sim.walls.force).sum()
    # each pair force enters twice with opposite signs; the sum of ~100 terms of
    # magnitude <= scale leaves round-off ~1e-16 scale: 1e-12 is machine precision here
    assert np.abs(residual).max() < 1e-12 * scale
    # moments about the origin: sum_b (T_b + x_b x F_contact,b) + sum_w (M_w + c_w x F_w) = 0
    contact_force = sim.bodies.force - weight
    moment = sim.bodies.torque.sum(axis=0) + np.cross(position, contact_force).sum(axis=0)
    moment += sim.walls.moment.sum(axis=0) + np.cross(sim.walls.centre, sim.walls.force).sum(0)
    assert np.abs(moment).max() < 1e-12 * scale * 0.1  # lever arms <= 0.1 m
