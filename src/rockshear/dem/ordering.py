"""Spatial ordering of the bodies: spheres near in space stored near in memory.

Bodies are added in placement order, which is random in space, so the pair loop fetches
sphere j from anywhere in the arrays; once they outgrow the caches, that costs more than the
arithmetic. Renumbering the bodies in the order of the neighbour grid's cells (the cells of
``neighbours.find_sphere_pairs``, z fastest) puts the spheres of one column of cells in one
stretch of memory, as LAMMPS does when it sorts atoms by bin.

Renumbering is a permutation of the state: the contact lists are carried over with their
history (a pair whose spheres swap order gets its per-sphere vectors negated), so the
physics is unchanged and only the summation order, hence the rounding, differs.
"""

import numpy as np

from . import state as S
from .neighbours import cell_grid


def cell_order(centroids, lo, hi, reach):
    """The body order (old index of each new body) by the cell of the centroid on the
    neighbour grid of cells at least ``reach`` wide over [lo, hi], z fastest; stable within
    a cell."""
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    shape, width = cell_grid(lo, hi, float(reach))
    cell = np.clip(((centroids - lo) / width).astype(np.int64), 0, shape - 1)
    key = (cell[:, 0] * shape[1] + cell[:, 1]) * shape[2] + cell[:, 2]
    return np.argsort(key, kind="stable")


def _permute_rows(record, order, skip=()):
    for name in record._fields:
        if name not in skip:
            array = getattr(record, name)
            array[:] = array[order]


def _sphere_order(first_sphere, order):
    """Old index of each new sphere when the bodies take ``order`` (members kept together)."""
    counts = np.diff(first_sphere)[order]
    new_first = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    start_shift = np.repeat(first_sphere[order] - new_first[:-1], counts)
    return start_shift + np.arange(new_first[-1]), new_first, counts


def _renumber_pairs(pairs, n_pairs, new_of_old):
    """Sphere ids of the listed pairs in the new numbering, still i < j and grouped by i."""
    a = new_of_old[pairs.first[:n_pairs]]
    b = new_of_old[pairs.second[:n_pairs]]
    swapped = a > b
    # shear_force and force are stored as acting on sphere i: the other sphere feels -f
    for name in ("shear_force", "force"):
        pairs_vectors = getattr(pairs, name)
        pairs_vectors[:n_pairs][swapped] *= -1.0
    first, second = np.where(swapped, b, a), np.where(swapped, a, b)
    order = np.lexsort((second, first))
    for name in S.PAIR_CARRIED:
        array = getattr(pairs, name)
        array[:n_pairs] = array[:n_pairs][order]
    pairs.first[:n_pairs] = first[order]
    pairs.second[:n_pairs] = second[order]
    _csr_starts(pairs.pair_start, pairs.first[:n_pairs])


def _renumber_wall_contacts(contacts, n_contacts, new_of_old):
    sphere = new_of_old[contacts.sphere[:n_contacts]]
    order = np.lexsort((contacts.wall[:n_contacts], sphere))
    for name in ("wall", *S.WALL_CARRIED):
        array = getattr(contacts, name)
        array[:n_contacts] = array[:n_contacts][order]
    contacts.sphere[:n_contacts] = sphere[order]
    _csr_starts(contacts.sphere_start, contacts.sphere[:n_contacts])


def _csr_starts(starts, sorted_ids):
    """starts[s]:starts[s + 1] is the run of ``sorted_ids`` equal to s."""
    starts[:] = np.searchsorted(sorted_ids, np.arange(starts.shape[0]), side="left")


def renumber_bodies(bodies, spheres, pairs, n_pairs, wall_contacts, n_wall_contacts, order):
    """Put body ``order[k]`` at index k, in place: the bodies, their spheres (kept together)
    and the listed contacts with their history."""
    sphere_order, new_first, counts = _sphere_order(bodies.first_sphere, order)
    _permute_rows(bodies, order, skip=("first_sphere",))
    bodies.first_sphere[:] = new_first
    _permute_rows(spheres, sphere_order, skip=("body",))
    spheres.body[:] = np.repeat(np.arange(order.shape[0], dtype=np.int64), counts)
    new_of_old = np.empty_like(sphere_order)
    new_of_old[sphere_order] = np.arange(sphere_order.shape[0])
    _renumber_pairs(pairs, n_pairs, new_of_old)
    _renumber_wall_contacts(wall_contacts, n_wall_contacts, new_of_old)
