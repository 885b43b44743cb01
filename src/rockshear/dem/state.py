"""Engine state as flat float64 arrays (structure of arrays), grouped in named tuples.

Numba kernels receive these tuples; the arrays inside are mutated in place. Shapes use
``n`` bodies, ``m`` member spheres, ``w`` walls, ``c`` pair-contact capacity and ``cw``
wall-contact capacity.
"""

from collections import namedtuple

import numpy as np

Bodies = namedtuple(
    "Bodies",
    [
        "position",  # (n, 3) m, centroid in the world frame
        "quaternion",  # (n, 4) body -> world rotation (w, x, y, z)
        "velocity",  # (n, 3) m/s, at the half step t - dt/2 (leapfrog)
        "angular_momentum",  # (n, 3) kg m^2/s, world frame, half step
        "angular_velocity",  # (n, 3) rad/s, world frame, half step
        "mass",  # (n,) kg
        "principal_inertia",  # (n, 3) kg m^2, body (principal) frame
        "template",  # (n,) int64 clump template id (-1: single sphere)
        "first_sphere",  # (n + 1,) int64: members of body b are first_sphere[b]:first_sphere[b+1]
        "force",  # (n, 3) N, contact + gravity force of the current step
        "torque",  # (n, 3) N m about the centroid, world frame
        # per-body results of the last step, reduced after the body loop (which then
        # vectorises: a running sum or maximum across bodies would keep it scalar)
        "translation_loss",  # (n,) J, local damping of the translation
        "rotation_loss",  # (n,) J, local damping of the rotation
        "displacement_sq",  # (n,) m^2, largest squared travel of its spheres since the rebuild
    ],
)

Spheres = namedtuple(
    "Spheres",
    [
        "body",  # (m,) int64 owning body
        "offset",  # (m, 3) m, centre in the body frame
        "radius",  # (m,) m
        "position",  # (m, 3) m, world centre, refreshed every step
        "velocity",  # (m, 3) m/s, velocity of the centre, v + omega x (centre - centroid)
        "position_at_rebuild",  # (m, 3) m, world centre at the last neighbour rebuild
        "normal_stiffness",  # (m,) N/m, the body's kn (combined in series per contact)
        "shear_stiffness",  # (m,) N/m
        "friction",  # (m,) Coulomb coefficient
    ],
)

Walls = namedtuple(
    "Walls",
    [
        "centre",  # (w, 3) m
        "axis_u",  # (w, 3) unit in-plane axis
        "axis_v",  # (w, 3) unit in-plane axis
        "half_u",  # (w,) m, half extent along axis_u
        "half_v",  # (w,) m
        "normal",  # (w, 3) unit, points to the side where particles are
        "velocity",  # (w, 3) m/s, prescribed
        "normal_stiffness",  # (w,) N/m
        "shear_stiffness",  # (w,) N/m
        "friction",  # (w,)
        "force",  # (w, 3) N exerted by the particles on the wall (this step)
        "moment",  # (w, 3) N m about the wall centre (this step)
        "work",  # (w,) J, accumulated work done by the wall on the particles
        "travel_since_rebuild",  # (w,) m, path length since the last neighbour rebuild
    ],
)

PairContacts = namedtuple(
    "PairContacts",
    [
        "first",  # (c,) int64 sphere i (i < j)
        "second",  # (c,) int64 sphere j
        "pair_start",  # (m + 1,) int64: pairs with first == i are pair_start[i]:pair_start[i+1]
        "slot_start",  # (m + 1,) int64 CSR: sphere s sums slot rows slot[slot_start[s]:[s+1]]
        "slot",  # (2c,) int64 slot rows grouped by sphere: p (pair p on i) or c + p (on j)
        "slot_force",  # (2c, 3) N, force of one pair on one sphere (row p on i, c + p on j)
        "slot_torque",  # (2c, 3) N m, its moment about that sphere's centre
        "normal_force",  # (c,) N, magnitude (0 when not touching)
        "dashpot_force",  # (c,) N, viscous part of the normal force of the last step
        "normal_velocity",  # (c,) m/s, relative normal velocity seen by the last step
        "shear_force",  # (c, 3) N on sphere i, stored history
        "force",  # (c, 3) N total contact force on sphere i
        "point",  # (c, 3) m contact point
        # the pair's material, combined once per neighbour rebuild (not per step)
        "normal_stiffness",  # (c,) N/m, series kn of the two spheres
        "shear_stiffness",  # (c,) N/m, series ks
        "friction",  # (c,) min of the two Coulomb coefficients
        # energy dissipated by each pair in the last step (summed after the force loop)
        "friction_work",  # (c,) J, slip, plus the shear spring's energy when a pair opens
        "viscous_work",  # (c,) J, dashpot
    ],
)

# Per-pair vectors the force loop reads and writes stored column by column (Fortran order;
# shape and indexing unchanged): each component is then one contiguous array, which the
# vectorised loop loads and stores whole instead of shuffling (x, y, z) rows apart.
PAIR_COLUMN_MAJOR = ("slot_force", "slot_torque", "shear_force", "force", "point")

WallContacts = namedtuple(
    "WallContacts",
    [
        "sphere",  # (cw,) int64
        "wall",  # (cw,) int64
        "sphere_start",  # (m + 1,) int64 CSR: contacts of sphere s, sorted by sphere
        "normal_force",  # (cw,) N
        "dashpot_force",  # (cw,) N
        "normal_velocity",  # (cw,) m/s
        "shear_force",  # (cw, 3) N on the sphere, stored history
        "force",  # (cw, 3) N total force on the sphere
        "torque",  # (cw, 3) N m, its moment about the sphere's centre
        "point",  # (cw, 3) m
        # the contact's material, combined once per neighbour rebuild (not per step)
        "normal_stiffness",  # (cw,) N/m, series kn of sphere and wall
        "shear_stiffness",  # (cw,) N/m, series ks
        "friction",  # (cw,) min of the two Coulomb coefficients
    ],
)

Params = namedtuple(
    "Params",
    [
        "dt",  # s
        "gravity",  # (3,) m/s^2
        "local_damping",  # alpha of F_d = -alpha |F| sign(v)
        "damp_gravity",  # bool: bodies in free flight (no contact) are damped too
        "viscous_damping",  # critical ratio beta of the normal dashpot
        "skin",  # m, Verlet skin
        "max_overlap_ratio",  # guard: overlap / smaller radius
        "domain_lo",  # (3,) m
        "domain_hi",  # (3,) m
        "single_spheres",  # bool: every body is one sphere at its centroid (fused body pass)
        "track_sphere_orientation",  # bool: advance single spheres' quaternions
        "chunks",  # the parallel passes split their loops in this many chunks (1: serial)
    ],
)

# Slots of the int64 ``counters`` array shared with the kernels.
N_PAIRS, N_WALL_PAIRS, NEED_REBUILD, REBUILDS, STEP, STATUS, STATUS_STEP, STATUS_INDEX = range(8)
STATUS_EXTRA = 8
N_COUNTERS = 9
# Slots of the float64 ``accumulators`` array. RADIUS_GROWTH (m) is the largest growth of a
# sphere radius since the last rebuild (radius expansion): it uses up the skin as a
# displacement does.
FRICTION_DISSIPATION, LOCAL_DAMPING_DISSIPATION, VISCOUS_DISSIPATION, TIME = range(4)
RADIUS_GROWTH = 4
N_ACCUMULATORS = 5

# Status codes set by the step loop.
OK, NOT_FINITE, EXCESSIVE_OVERLAP, LEFT_DOMAIN, PAIR_CAPACITY, WALL_CAPACITY = range(6)


# What a listed contact carries from step to step besides its ends: its history (forces of
# the last step, where it acted) and its combined material; the force slots and the work
# terms are rewritten every step or at the rebuild.
PAIR_CARRIED = (
    "normal_force",
    "dashpot_force",
    "normal_velocity",
    "shear_force",
    "force",
    "point",
    "normal_stiffness",
    "shear_stiffness",
    "friction",
)
WALL_CARRIED = (*PAIR_CARRIED[:5], "torque", *PAIR_CARRIED[5:])


def empty_pair_contacts(n_spheres, capacity):
    c = int(capacity)
    return PairContacts(
        first=np.zeros(c, np.int64),
        second=np.zeros(c, np.int64),
        pair_start=np.zeros(n_spheres + 1, np.int64),
        slot_start=np.zeros(n_spheres + 1, np.int64),
        slot=np.zeros(2 * c, np.int64),
        slot_force=np.zeros((2 * c, 3), order="F"),
        slot_torque=np.zeros((2 * c, 3), order="F"),
        normal_force=np.zeros(c),
        dashpot_force=np.zeros(c),
        normal_velocity=np.zeros(c),
        shear_force=np.zeros((c, 3), order="F"),
        force=np.zeros((c, 3), order="F"),
        point=np.zeros((c, 3), order="F"),
        normal_stiffness=np.zeros(c),
        shear_stiffness=np.zeros(c),
        friction=np.zeros(c),
        friction_work=np.zeros(c),
        viscous_work=np.zeros(c),
    )


def pair_contacts_from(arrays):
    """PairContacts from {field: array} (a checkpoint), in the layout the kernels expect."""
    return PairContacts(
        **{
            f: np.asfortranarray(arrays[f]) if f in PAIR_COLUMN_MAJOR else np.array(arrays[f])
            for f in PairContacts._fields
        }
    )


def empty_wall_contacts(n_spheres, capacity):
    c = int(capacity)
    return WallContacts(
        sphere=np.zeros(c, np.int64),
        wall=np.zeros(c, np.int64),
        sphere_start=np.zeros(n_spheres + 1, np.int64),
        normal_force=np.zeros(c),
        dashpot_force=np.zeros(c),
        normal_velocity=np.zeros(c),
        shear_force=np.zeros((c, 3)),
        force=np.zeros((c, 3)),
        torque=np.zeros((c, 3)),
        point=np.zeros((c, 3)),
        normal_stiffness=np.zeros(c),
        shear_stiffness=np.zeros(c),
        friction=np.zeros(c),
    )


def grow_pair_contacts(old, n_spheres, capacity, n_used):
    """A larger PairContacts holding the first ``n_used`` pairs of ``old`` (history kept)."""
    new = empty_pair_contacts(n_spheres, capacity)
    for name in ("first", "second", *PAIR_CARRIED):
        getattr(new, name)[:n_used] = getattr(old, name)[:n_used]
    new.pair_start[:] = old.pair_start
    return new


def grow_wall_contacts(old, n_spheres, capacity, n_used):
    new = empty_wall_contacts(n_spheres, capacity)
    for name in ("sphere", "wall", *WALL_CARRIED):
        getattr(new, name)[:n_used] = getattr(old, name)[:n_used]
    new.sphere_start[:] = old.sphere_start
    return new
