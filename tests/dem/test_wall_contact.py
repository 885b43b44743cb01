"""Sphere-rectangle contact: the nearest point of the rectangle, over its face, beyond an edge
and beyond a corner.

The force of an overlap delta = r - d (d the distance from the centre to the nearest point q)
is K delta along (x - q) / d, with K the series stiffness of sphere and wall; a centre behind
the face does not touch (walls are one-sided over their face), while an edge is touched from
either side of the plane.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rockshear.dem.contact import series_stiffness, wall_contact_geometry
from rockshear.dem.engine import Simulation
from rockshear.dem.scene import Scene

RHO = 2650.0
RADIUS = 0.01
HALF_U, HALF_V = 0.03, 0.02
# a tilted rectangle: normal and axes not along the coordinate axes
NORMAL = np.array([0.0, 0.6, 0.8])
AXIS_U = np.array([1.0, 0.0, 0.0])
AXIS_V = np.cross(NORMAL, AXIS_U)
CENTRE = np.array([0.01, -0.02, 0.005])


def nearest_point(x):
    """Brute force: clamp the in-plane coordinates of x to the rectangle."""
    d = x - CENTRE
    u = np.clip(d @ AXIS_U, -HALF_U, HALF_U)
    v = np.clip(d @ AXIS_V, -HALF_V, HALF_V)
    return CENTRE + u * AXIS_U + v * AXIS_V


def force_on_sphere_at(offset_u, offset_v, height):
    """Wall force on a sphere at rest whose centre is at (u, v, height) in the wall's frame."""
    x = CENTRE + offset_u * AXIS_U + offset_v * AXIS_V + height * NORMAL
    scene = Scene((-0.1,) * 3, (0.1,) * 3)
    scene.add_wall(CENTRE, NORMAL, AXIS_U, HALF_U, HALF_V, friction=0.5)
    scene.add_sphere(x, RADIUS, RHO)
    sim = Simulation(scene, gravity=(0.0, 0.0, 0.0))
    sim.run(1)  # forces of the first step are those of the initial positions
    touching = sim.wall_contacts.normal_force[: sim.counters[1]] != 0.0
    return x, sim.wall_contacts.force[: sim.counters[1]][touching]


@pytest.mark.parametrize(
    "where, offset_u, offset_v, height",
    [
        ("face", 0.01, -0.015, RADIUS - 2e-4),
        ("edge", HALF_U + 0.004, 0.005, 0.006),
        ("corner", -HALF_U - 0.003, HALF_V + 0.005, 0.006),
    ],
)
def test_overlap_with_the_nearest_point_of_the_rectangle_gives_k_delta_along_x_minus_q(
    where, offset_u, offset_v, height
):
    x, forces = force_on_sphere_at(offset_u, offset_v, height)
    q = nearest_point(x)
    distance = np.linalg.norm(x - q)
    assert distance < RADIUS, where
    expected = series_stiffness(1e8, 1e9) * (RADIUS - distance) * (x - q) / distance
    assert len(forces) == 1
    np.testing.assert_allclose(forces[0], expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


def test_a_centre_behind_the_wall_plane_does_not_touch():
    _, forces = force_on_sphere_at(0.0, 0.0, -0.2 * RADIUS)
    assert len(forces) == 0


@pytest.mark.parametrize("height", [0.003, 0.0, -0.003])
def test_an_edge_is_touched_from_either_side_of_the_plane(height):
    """Beyond the edge the nearest point is on the edge, whatever side of the plane the
    centre is on: K delta along (x - q) / d."""
    x, forces = force_on_sphere_at(HALF_U + 0.006, 0.0, height)
    q = nearest_point(x)
    distance = np.linalg.norm(x - q)
    expected = series_stiffness(1e8, 1e9) * (RADIUS - distance) * (x - q) / distance
    assert len(forces) == 1
    np.testing.assert_allclose(forces[0], expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


def test_a_sphere_bouncing_off_an_edge_across_the_plane_conserves_energy():
    """No damping, no friction: a sphere hits a plate's edge while its centre crosses the
    plate's plane (the contact lasts about pi sqrt(m / K) = 35 us, the centre moves down 35 um
    meanwhile). Kinetic + strain energy are kept through the bounce; a contact dropped at the
    crossing while loaded would lose its strain energy at once."""
    z0 = 1e-5
    scene = Scene((-0.1,) * 3, (0.1,) * 3)
    scene.add_wall((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), HALF_U, HALF_V)
    scene.add_sphere((HALF_U + np.sqrt(RADIUS**2 - z0**2), 0.0, z0), RADIUS, RHO)
    sim = Simulation(scene, gravity=(0.0, 0.0, 0.0), local_damping=0.0)
    sim.bodies.velocity[0] = (-0.1, 0.0, -1.0)  # into the edge and down across the plane
    start = sim.energy()["kinetic_translational"]
    sim.run(int(1e-4 / sim.dt))
    assert sim.bodies.position[0, 2] < -5e-5  # crossed the plane
    assert sim.bodies.velocity[0, 0] > 0.09  # bounced off the edge
    end = sim.energy()
    assert end["kinetic_translational"] + end["strain"] == pytest.approx(start, rel=1e-3)


coordinate = st.floats(-0.06, 0.06, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(coordinate, coordinate, st.floats(1e-6, 0.05))
def test_contact_geometry_matches_brute_force_nearest_point(offset_u, offset_v, height):
    x = CENTRE + offset_u * AXIS_U + offset_v * AXIS_V + height * NORMAL
    arrays = [a[None, :] for a in (CENTRE, AXIS_U, AXIS_V, NORMAL)]
    h, distance, nx, ny, nz = wall_contact_geometry(
        *arrays, np.array([HALF_U]), np.array([HALF_V]), 0, *x
    )
    q = nearest_point(x)
    assert h == pytest.approx(height, abs=1e-15)
    assert distance == pytest.approx(np.linalg.norm(x - q), rel=1e-12)
    np.testing.assert_allclose((nx, ny, nz), (x - q) / np.linalg.norm(x - q), atol=1e-12)
