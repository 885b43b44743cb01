"""Quantities measured on the engine state, in the words of the laboratory and of PFC."""

import numpy as np

from ..dem import state as S
from ..dem.servo import servo_velocity as engine_servo_velocity
from ..dem.servo import touching_stiffness


def unbalanced_force_ratio(sim):
    """Mean |net force| over bodies / mean |contact force| over touching contacts (PFC)."""
    n_p, n_w = sim.counters[S.N_PAIRS], sim.counters[S.N_WALL_PAIRS]
    forces = np.concatenate([sim.pairs.force[:n_p], sim.wall_contacts.force[:n_w]])
    magnitudes = np.linalg.norm(forces, axis=1)
    touching = magnitudes[magnitudes > 0.0]
    if touching.size == 0:
        return float("inf")
    return float(np.linalg.norm(sim.bodies.force, axis=1).mean() / touching.mean())


def touching_body_pairs(sim):
    """(n, 2) array of distinct body pairs with at least one touching member contact."""
    n_p = sim.counters[S.N_PAIRS]
    touching = sim.pairs.normal_force[:n_p] > 0.0
    body = sim.spheres.body
    i = body[sim.pairs.first[:n_p][touching]]
    j = body[sim.pairs.second[:n_p][touching]]
    pairs = np.stack([np.minimum(i, j), np.maximum(i, j)], axis=1)
    return np.unique(pairs, axis=0) if pairs.size else pairs.reshape(0, 2)


def coordination_number(sim):
    """Mean number of particle neighbours in contact, 2 N_c / N_bodies (walls excluded)."""
    return 2.0 * len(touching_body_pairs(sim)) / sim.bodies.mass.shape[0]


def specimen_surface(sim):
    """Highest point of any particle, m."""
    return float((sim.spheres.position[:, 2] + sim.spheres.radius).max())


def wall_contact_stiffness(sim, wall):
    """Sum of the normal stiffnesses of the contacts now touching ``wall``, N/m."""
    n_w = sim.counters[S.N_WALL_PAIRS]
    return float(touching_stiffness(sim.spheres, sim.walls, sim.wall_contacts, n_w, wall))


def servo_velocity(sim, wall, area, stress_error, interval, gain, max_velocity, min_contacts=0):
    """Velocity along the wall's outward direction that removes ``gain`` of the stress error
    (Pa, measured minus target) in one servo interval if the specimen were rigid:
    v = gain A e / (K dt_servo), K the stiffness of the wall's contacts (PFC's servo).

    With ``min_contacts`` K is at least that many particle contacts on the wall: a wall
    touching nothing (or one particle) then approaches at the speed that would build ``gain``
    of the error on its first contact in one interval (at k = 1e9 N/m a plunge at the largest
    velocity adds hundreds of kPa per interval). Without, a wall touching nothing comes
    towards the specimen at the largest velocity."""
    n_w = sim.counters[S.N_WALL_PAIRS]
    return float(
        engine_servo_velocity(
            sim.spheres,
            sim.walls,
            sim.wall_contacts,
            n_w,
            wall,
            float(area),
            float(stress_error),
            float(interval),
            float(gain),
            float(max_velocity),
            float(min_contacts),
        )
    )


def mechanical_coordination_number(sim):
    """Coordination number without rattlers: bodies with fewer than 2 particle contacts are
    removed, repeatedly (a body they held may drop below 2 in turn); 2 N_c / N over the rest
    (Thornton's mechanical coordination number), 0 when no body remains."""
    pairs = touching_body_pairs(sim)
    n = sim.bodies.mass.shape[0]
    while pairs.size:
        degree = np.bincount(pairs.ravel(), minlength=n)
        keep = (degree[pairs[:, 0]] >= 2) & (degree[pairs[:, 1]] >= 2)
        if keep.all():
            return 2.0 * len(pairs) / np.count_nonzero(degree)
        pairs = pairs[keep]
    return 0.0
