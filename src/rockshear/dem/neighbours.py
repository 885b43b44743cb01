"""Neighbour search: a counting-sort cell grid feeding Verlet lists with a skin.

A sphere pair (i < j, different bodies) is listed when |x_i - x_j| < r_i + r_j + skin, a
sphere-wall pair when the distance to the rectangle is below r + skin. The lists stay valid
while no listed distance can have closed by more than the skin, which holds as long as

    max_s |x_s - x_s(rebuild)| + max_w travel_w(rebuild)  <  skin / 2,

the criterion the step loop checks (member-sphere displacement includes clump rotation).
Rebuilding carries each surviving pair's stored shear force over (contact history) and
combines the two spheres' stiffnesses and friction of every listed pair.
"""

import numpy as np
from numba import njit

from .contact import series_stiffness, wall_contact_geometry


@njit(cache=True, error_model="numpy")
def _cell_of(x, lo, width, n_cells):
    c = int((x - lo) / width)
    return min(max(c, 0), n_cells - 1)


@njit(cache=True, error_model="numpy")
def cell_grid(lo, hi, reach):
    """The neighbour grid over [lo, hi]: cells per axis (at least ``reach`` wide, at least
    one) and their widths."""
    shape = np.empty(3, np.int64)
    width = np.empty(3)
    for d in range(3):
        shape[d] = max(1, int((hi[d] - lo[d]) / reach))
        width[d] = (hi[d] - lo[d]) / shape[d]
    return shape, width


@njit(cache=True, error_model="numpy")
def _sort_into_cells(positions, lo, width, shape):
    """Counting sort of the spheres by cell: (cell_start, sorted sphere ids, cell of each)."""
    m = positions.shape[0]
    n_cells = shape[0] * shape[1] * shape[2]
    cell_of_sphere = np.empty((m, 3), np.int64)
    count = np.zeros(n_cells + 1, np.int64)
    for s in range(m):
        cx = _cell_of(positions[s, 0], lo[0], width[0], shape[0])
        cy = _cell_of(positions[s, 1], lo[1], width[1], shape[1])
        cz = _cell_of(positions[s, 2], lo[2], width[2], shape[2])
        cell_of_sphere[s, 0], cell_of_sphere[s, 1], cell_of_sphere[s, 2] = cx, cy, cz
        count[(cx * shape[1] + cy) * shape[2] + cz + 1] += 1
    for c in range(n_cells):
        count[c + 1] += count[c]
    fill = count[:-1].copy()
    order = np.empty(m, np.int64)
    for s in range(m):
        cx, cy, cz = cell_of_sphere[s, 0], cell_of_sphere[s, 1], cell_of_sphere[s, 2]
        c = (cx * shape[1] + cy) * shape[2] + cz
        order[fill[c]] = s
        fill[c] += 1
    return count, order, cell_of_sphere


@njit(cache=True, error_model="numpy")
def find_sphere_pairs(spheres, skin, lo, hi, capacity):
    """Candidate pairs (i < j, different bodies) within r_i + r_j + skin, grouped by i.

    Returns (first, second, pair_start, n_found); when n_found > capacity only the count is
    meaningful and the caller must grow its arrays.
    """
    x = spheres.position
    radius = spheres.radius
    body = spheres.body  # bound here: a record field read in the loop costs a reference
    m = x.shape[0]
    shape, width = cell_grid(lo, hi, 2.0 * radius.max() + skin)
    cell_start, order, cell_of_sphere = _sort_into_cells(x, lo, width, shape)
    first = np.empty(capacity, np.int64)
    second = np.empty(capacity, np.int64)
    pair_start = np.zeros(m + 1, np.int64)
    n = 0
    for i in range(m):
        pair_start[i] = min(n, capacity)
        ci0, ci1, ci2 = cell_of_sphere[i, 0], cell_of_sphere[i, 1], cell_of_sphere[i, 2]
        z_lo, z_hi = max(ci2 - 1, 0), min(ci2 + 1, shape[2] - 1)
        for ax in range(max(ci0 - 1, 0), min(ci0 + 2, shape[0])):
            for ay in range(max(ci1 - 1, 0), min(ci1 + 2, shape[1])):
                # cells along z are consecutive in the sort: three cells, one range
                column = (ax * shape[1] + ay) * shape[2]
                for k in range(cell_start[column + z_lo], cell_start[column + z_hi + 1]):
                    j = order[k]
                    if j <= i or body[j] == body[i]:
                        continue
                    cutoff = radius[i] + radius[j] + skin
                    dx = x[i, 0] - x[j, 0]
                    dy = x[i, 1] - x[j, 1]
                    dz = x[i, 2] - x[j, 2]
                    if dx * dx + dy * dy + dz * dz < cutoff * cutoff:
                        if n < capacity:
                            first[n] = i
                            second[n] = j
                        n += 1
    pair_start[m] = min(n, capacity)
    return first, second, pair_start, n


@njit(cache=True, error_model="numpy")
def find_wall_contacts(spheres, walls, skin, capacity):
    """Sphere-wall candidates (within r + skin of the rectangle; over the face, less than skin
    behind it), sorted by sphere."""
    x = spheres.position
    m = x.shape[0]
    c, u, v, normal = walls.centre, walls.axis_u, walls.axis_v, walls.normal
    sphere = np.empty(capacity, np.int64)
    wall = np.empty(capacity, np.int64)
    sphere_start = np.zeros(m + 1, np.int64)
    n = 0
    for s in range(m):
        sphere_start[s] = min(n, capacity)
        for w in range(c.shape[0]):
            _, d, _, _, _ = wall_contact_geometry(
                c, u, v, normal, walls.half_u, walls.half_v, w, x[s, 0], x[s, 1], x[s, 2]
            )
            # over the face d is the height (negative behind it); beyond an edge the distance
            # to the edge, touched from either side
            if -skin < d < spheres.radius[s] + skin:
                if n < capacity:
                    sphere[n] = s
                    wall[n] = w
                n += 1
    sphere_start[m] = min(n, capacity)
    return sphere, wall, sphere_start, n


@njit(cache=True, error_model="numpy")
def _carry_pair_history(pairs, n_old, first, second, n_new):
    """Index in the old list of each new pair (-1: new), for carrying the history over."""
    old = np.full(n_new, -1, np.int64)
    for p in range(n_new):
        i = first[p]
        for q in range(pairs.pair_start[i], pairs.pair_start[i + 1]):
            if q < n_old and pairs.second[q] == second[p] and pairs.first[q] == i:
                old[p] = q
                break
    return old


@njit(cache=True, error_model="numpy")
def _carry_wall_history(contacts, n_old, sphere, wall, n_new):
    old = np.full(n_new, -1, np.int64)
    for k in range(n_new):
        s = sphere[k]
        for q in range(contacts.sphere_start[s], contacts.sphere_start[s + 1]):
            if q < n_old and contacts.wall[q] == wall[k] and contacts.sphere[q] == s:
                old[k] = q
                break
    return old


@njit(cache=True, error_model="numpy")
def _reorder_history(contacts, old, n_new):
    """Contact history (forces of the last step) of surviving contacts in the new order."""
    normal = np.zeros(n_new)
    dashpot = np.zeros(n_new)
    velocity = np.zeros(n_new)
    shear = np.zeros((n_new, 3))
    for k in range(n_new):
        q = old[k]
        if q >= 0:
            normal[k] = contacts.normal_force[q]
            dashpot[k] = contacts.dashpot_force[q]
            velocity[k] = contacts.normal_velocity[q]
            shear[k, :] = contacts.shear_force[q, :]
    contacts.normal_force[:n_new] = normal
    contacts.dashpot_force[:n_new] = dashpot
    contacts.normal_velocity[:n_new] = velocity
    contacts.shear_force[:n_new] = shear


@njit(cache=True, error_model="numpy")
def _assign_force_slots(pairs, n_pairs, n_spheres):
    """List each sphere's force slots, grouped by sphere in increasing pair order.

    Pair p writes its action on sphere i into slot row p and its reaction on sphere j into
    row c + p (c the capacity): its own rows, so the writes never race, and contiguous ones,
    so the force loop stores them as whole vectors. A body sums its spheres' listed rows in
    this fixed order.
    """
    c = pairs.first.shape[0]
    start = pairs.slot_start
    start[:] = 0
    for p in range(n_pairs):
        start[pairs.first[p] + 1] += 1
        start[pairs.second[p] + 1] += 1
    for s in range(n_spheres):
        start[s + 1] += start[s]
    fill = start[:-1].copy()
    for p in range(n_pairs):
        i = pairs.first[p]
        j = pairs.second[p]
        pairs.slot[fill[i]] = p
        fill[i] += 1
        pairs.slot[fill[j]] = c + p
        fill[j] += 1
    pairs.slot_force[:, :] = 0.0
    pairs.slot_torque[:, :] = 0.0


@njit(cache=True, error_model="numpy")
def _combine_materials(contacts, n_contacts, a, index_a, b, index_b):
    """Series stiffnesses and the smaller friction of each listed contact between element
    index_a[k] of a and index_b[k] of b (spheres or walls), so that the force loop reads one
    value per contact instead of combining two every step."""
    for k in range(n_contacts):
        i, j = index_a[k], index_b[k]
        contacts.normal_stiffness[k] = series_stiffness(
            a.normal_stiffness[i], b.normal_stiffness[j]
        )
        contacts.shear_stiffness[k] = series_stiffness(a.shear_stiffness[i], b.shear_stiffness[j])
        contacts.friction[k] = min(a.friction[i], b.friction[j])


@njit(cache=True, error_model="numpy")
def rebuild_neighbour_lists(spheres, walls, pairs, wall_contacts, counters, params):
    """Rebuild both Verlet lists in place; returns 0, or the capacity needed (pairs, walls)."""
    m = spheres.position.shape[0]
    first, second, pair_start, n_pairs = find_sphere_pairs(
        spheres, params.skin, params.domain_lo, params.domain_hi, pairs.first.shape[0]
    )
    if n_pairs > pairs.first.shape[0]:
        return n_pairs, 0
    sphere, wall, sphere_start, n_walls = find_wall_contacts(
        spheres, walls, params.skin, wall_contacts.sphere.shape[0]
    )
    if n_walls > wall_contacts.sphere.shape[0]:
        return 0, n_walls
    old = _carry_pair_history(pairs, counters[0], first, second, n_pairs)
    _reorder_history(pairs, old, n_pairs)
    pairs.first[:n_pairs] = first[:n_pairs]
    pairs.second[:n_pairs] = second[:n_pairs]
    pairs.pair_start[:] = pair_start
    pairs.force[:n_pairs] = 0.0
    _combine_materials(pairs, n_pairs, spheres, pairs.first, spheres, pairs.second)
    _assign_force_slots(pairs, n_pairs, m)
    old = _carry_wall_history(wall_contacts, counters[1], sphere, wall, n_walls)
    _reorder_history(wall_contacts, old, n_walls)
    wall_contacts.sphere[:n_walls] = sphere[:n_walls]
    wall_contacts.wall[:n_walls] = wall[:n_walls]
    wall_contacts.sphere_start[:] = sphere_start
    wall_contacts.force[:n_walls] = 0.0
    wall_contacts.torque[:n_walls] = 0.0
    _combine_materials(
        wall_contacts, n_walls, spheres, wall_contacts.sphere, walls, wall_contacts.wall
    )
    counters[0] = n_pairs
    counters[1] = n_walls
    spheres.position_at_rebuild[:, :] = spheres.position
    walls.travel_since_rebuild[:] = 0.0
    return 0, 0
