"""Renumbering the bodies by cell (``Simulation.sort_bodies_by_cell``) is a permutation.

A packing with frictional contacts (stored shear forces) is renumbered: the bodies must come
in the neighbour grid's cell order with their spheres kept together, every contact must keep
its history (a pair whose spheres swap order carries its force negated), and the motion must
be the unsorted motion, body for body, up to rounding.
"""

import numpy as np
import pytest
from scenes import clump_gas

from rockshear.dem.engine import Simulation
from rockshear.dem.ordering import cell_order

GRAVITY = (0.0, 0.0, -500.0)


@pytest.fixture(scope="module")
def packing():
    """Clumps piled on the floor under strong gravity: many sliding frictional contacts."""
    sim = Simulation(clump_gas(), gravity=GRAVITY)
    sim.run(10_000)
    assert sim.contact_count()[0] > 20
    return sim.state_arrays()


def restored(packing):
    sim = Simulation(clump_gas(), gravity=GRAVITY)
    sim.restore_state(packing)
    return sim


def test_bodies_come_in_cell_order_with_their_spheres_together(packing):
    sim = restored(packing)
    members = np.diff(sim.bodies.first_sphere)
    old_radii = np.split(sim.spheres.radius.copy(), sim.bodies.first_sphere[1:-1])
    order = sim.sort_bodies_by_cell()
    assert sorted(order) == list(range(len(order))) and not np.array_equal(order, np.sort(order))
    np.testing.assert_array_equal(np.diff(sim.bodies.first_sphere), members[order])
    for k, b in enumerate(order):
        a, c = sim.bodies.first_sphere[k], sim.bodies.first_sphere[k + 1]
        np.testing.assert_array_equal(sim.spheres.radius[a:c], old_radii[b])
        assert np.all(sim.spheres.body[a:c] == k)
    # sorting again changes nothing: the order is by cell
    np.testing.assert_array_equal(sim.sort_bodies_by_cell(), np.arange(len(order)))


def test_every_contact_keeps_its_history_through_the_renumbering(packing):
    """One step after sorting, every body feels the force and torque it feels unsorted.
    Dropping the stored shear forces, or not negating a swapped pair's, changes them."""
    plain, sorted_ = restored(packing), restored(packing)
    order = sorted_.sort_bodies_by_cell()
    assert sorted_.contact_count() == plain.contact_count()
    plain.run(1)
    sorted_.run(1)
    scale = np.abs(plain.bodies.force).max()
    np.testing.assert_allclose(sorted_.bodies.force, plain.bodies.force[order], atol=1e-9 * scale)
    scale = np.abs(plain.bodies.torque).max()
    np.testing.assert_allclose(sorted_.bodies.torque, plain.bodies.torque[order], atol=1e-9 * scale)


def test_a_sorted_run_follows_the_unsorted_one_body_for_body(packing):
    plain, sorted_ = restored(packing), restored(packing)
    order = sorted_.sort_bodies_by_cell()
    plain.set_wall_velocity(0, (0.0, 0.0, 0.05))
    sorted_.set_wall_velocity(0, (0.0, 0.0, 0.05))
    plain.run(300)
    sorted_.run(300)
    np.testing.assert_allclose(sorted_.bodies.position, plain.bodies.position[order], atol=1e-9)
    np.testing.assert_allclose(sorted_.bodies.quaternion, plain.bodies.quaternion[order], atol=1e-7)
    a, b = sorted_.energy(), plain.energy()
    for term in ("strain", "friction_dissipation", "gravity_work", "boundary_work"):
        assert a[term] == pytest.approx(b[term], rel=1e-6, abs=1e-12), term


def test_the_cell_order_is_z_fastest_on_the_grid():
    lo, hi = np.zeros(3), np.ones(3)
    centroids = np.array([[0.9, 0.1, 0.1], [0.1, 0.9, 0.1], [0.1, 0.1, 0.9], [0.1, 0.1, 0.1]])
    # cells of 0.5: (1,0,0) (0,1,0) (0,0,1) (0,0,0) -> keys 4, 2, 1, 0
    np.testing.assert_array_equal(cell_order(centroids, lo, hi, 0.5), [3, 2, 1, 0])
