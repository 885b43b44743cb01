"""The step loop's shortcuts agree with the formulas they replace.

* The stored shear force is turned into the new tangent plane with its magnitude kept;
  the rescale |F| / |projection| uses a series for small tilts and the exact root beyond.
* A frictionless contact (mu Fn = 0) skips the Coulomb cap: no shear force, no slip work.
* Local damping is -alpha |F| sign(v), zero at rest.
* Quaternions are renormalised with a series for 1 / sqrt(|q|^2) near unit length.
* Each listed contact holds its combined material (series kn and ks, min mu), set at the
  neighbour rebuild; changing the particles' friction reaches the contacts at the next step.
"""

import math

import numpy as np
import pytest

from rockshear.dem import state as S
from rockshear.dem.contact import (
    TILT_SERIES_LIMIT,
    coulomb_shear_force,
    series_stiffness,
    turn_into_tangent_plane,
)
from rockshear.dem.engine import Simulation
from rockshear.dem.integrate import _damped
from rockshear.dem.scene import Scene
from rockshear.dem.vector import inverse_norm

RHO = 2650.0
RADIUS = 0.01


def exact_turn(force, normal):
    """Projection on the plane normal to n, rescaled to the original magnitude."""
    projected = force - np.dot(force, normal) * normal
    return projected * np.linalg.norm(force) / np.linalg.norm(projected)


@pytest.mark.parametrize("tilt", [1e-9, 1e-6, 1e-3, 0.5 * math.sqrt(TILT_SERIES_LIMIT), 0.2, 1.2])
def test_turned_shear_force_keeps_its_magnitude_and_lies_in_the_tangent_plane(tilt):
    # a force in the old tangent plane (normal along z), the normal then tilted by `tilt`
    force = np.array([3.0, -4.0, 0.0])
    normal = np.array([math.sin(tilt), 0.0, math.cos(tilt)])
    turned = np.array(turn_into_tangent_plane(*force, *normal, 0.0))
    assert np.linalg.norm(turned) == pytest.approx(5.0, rel=1e-15)
    assert abs(np.dot(turned, normal)) < 1e-14 * 5.0
    assert turned == pytest.approx(exact_turn(force, normal), rel=1e-14, abs=1e-14)


def test_turn_uses_the_series_below_the_limit_and_the_root_above():
    # e = (F.n)^2 / |F|^2 = sin^2(tilt) just below and just above the switch: both branches
    # give the magnitude to round-off, so the switch is seamless
    force = np.array([1.0, 2.0, 0.0])
    along_force = force / np.linalg.norm(force)
    for e in (0.999 * TILT_SERIES_LIMIT, 1.001 * TILT_SERIES_LIMIT):
        sine = math.sqrt(e)
        normal = math.sqrt(1.0 - e) * np.array([0.0, 0.0, 1.0]) + sine * along_force
        turned = np.array(turn_into_tangent_plane(*force, *normal, 0.0))
        assert np.linalg.norm(turned) == pytest.approx(np.linalg.norm(force), rel=1e-15)
        assert turned == pytest.approx(exact_turn(force, normal), rel=1e-15)


def test_zero_stored_force_stays_zero_and_twist_turns_about_the_normal():
    assert turn_into_tangent_plane(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.3) == (0.0, 0.0, 0.0)
    # a small twist about n: F + twist n x F, magnitude to first order
    fx, fy, fz = turn_into_tangent_plane(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1e-3)
    assert (fx, fy, fz) == pytest.approx((1.0, 1e-3, 0.0), rel=1e-15)


def test_a_stored_force_along_the_new_normal_has_nothing_left_to_turn():
    # the exact branch (tilt of 90 degrees): the projection is zero, so is the turned force
    assert turn_into_tangent_plane(0.0, 0.0, 2.0, 0.0, 0.0, 1.0, 0.1) == (0.0, 0.0, 0.0)


def test_frictionless_cap_gives_no_shear_force_and_no_slip_work():
    # the shortcut for mu Fn = 0 agrees with the general cap: force zero, and the slip
    # work is that of the mean of stored (zero) and capped (zero) force, so zero too
    assert coulomb_shear_force(0.0, 0.0, 0.0, 0.3, -0.2, 0.1, 1e6, 1e-5, 0.0) == (0.0,) * 4
    fx, fy, fz, slip = coulomb_shear_force(0.0, 0.0, 0.0, 0.3, -0.2, 0.1, 1e6, 1e-5, 1e-300)
    assert max(abs(fx), abs(fy), abs(fz), abs(slip)) < 1e-290


@pytest.mark.parametrize("u", [0.0, 1e-12, -3e-9, 5e-7, -9.9e-5, 9.9e-5, 2e-4, -0.3, 3.0])
def test_quaternion_renormalisation_factor_matches_one_over_root(u):
    norm_sq = 1.0 + u
    assert inverse_norm(norm_sq) == pytest.approx(1.0 / math.sqrt(norm_sq), rel=2e-16, abs=0)


def two_spheres_on_a_wall(friction, wall_friction):
    scene = Scene((-0.05, -0.05, -0.01), (0.05, 0.05, 0.05))
    scene.add_wall(
        (0.0, 0.0, 0.0),
        (0.0, 0.0, 1.0),
        (1.0, 0.0, 0.0),
        0.05,
        0.05,
        normal_stiffness=1e9,
        friction=wall_friction,
    )
    scene.add_sphere((-0.99 * RADIUS, 0.0, RADIUS), RADIUS, RHO, friction=friction)
    scene.add_sphere((0.99 * RADIUS, 0.0, RADIUS), RADIUS, RHO, friction=friction)
    return Simulation(scene)


def test_contacts_hold_the_series_stiffness_and_the_smaller_friction():
    sim = two_spheres_on_a_wall(friction=0.6, wall_friction=0.25)
    sim.run(1)
    n_p, n_w = sim.counters[S.N_PAIRS], sim.counters[S.N_WALL_PAIRS]
    assert (n_p, n_w) == (1, 2)
    assert sim.pairs.normal_stiffness[0] == series_stiffness(1e8, 1e8)
    assert sim.pairs.shear_stiffness[0] == series_stiffness(
        sim.spheres.shear_stiffness[0], sim.spheres.shear_stiffness[1]
    )
    assert sim.pairs.friction[0] == 0.6
    assert np.all(sim.wall_contacts.normal_stiffness[:n_w] == series_stiffness(1e8, 1e9))
    assert np.all(sim.wall_contacts.friction[:n_w] == 0.25)


def test_changed_friction_reaches_the_listed_contacts_at_the_next_step():
    sim = two_spheres_on_a_wall(friction=0.0, wall_friction=0.6)
    sim.run(10)
    rebuilds = sim.n_rebuilds
    sim.set_friction(0.45)
    sim.run(1)
    n_w = sim.counters[S.N_WALL_PAIRS]
    assert sim.n_rebuilds == rebuilds + 1
    assert sim.pairs.friction[0] == 0.45
    assert np.all(sim.wall_contacts.friction[:n_w] == 0.45)


@pytest.mark.parametrize(
    "force, velocity, expected",
    [(2.0, 0.3, -1.4), (2.0, -0.3, 1.4), (-2.0, 0.3, -1.4), (-2.0, -1e-300, 1.4), (5.0, 0.0, 0.0)],
)
def test_local_damping_opposes_the_velocity_with_alpha_times_the_force(force, velocity, expected):
    # F_d = -alpha |F| sign(v), alpha = 0.7, and no damping force at rest (sign(0) = 0)
    assert _damped(force, velocity, 0.7) == expected
