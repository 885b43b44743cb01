"""The linear contact model (PFC style) and the contact-force stage of a step.

Symbols (per contact between sphere i and partner j, n the unit normal from j to i):

- overlap  delta = r_i + r_j - |x_i - x_j|   (sphere-wall: r_i - distance to the wall)
- stiffness in series  K = k_i k_j / (k_i + k_j)  (same rule for kn and ks)
- normal force  Fn = Kn delta - c_n v_n,  no tension (Fn >= 0); the optional dashpot has
  c_n = 2 beta sqrt(m_eff Kn) with beta the critical damping ratio
- shear force, incremental: the stored force is first turned into the current tangent
  plane (projection with its magnitude kept, plus the twist of the mean body spin about
  n), then  Fs <- Fs - Ks v_t dt, capped by Coulomb  |Fs| <= mu Fn_elastic, mu = min(mu_i, mu_j)
- kinematics: the contact point is in the middle of the overlap, arm_i = r_i - delta/2
  behind centre i along n; its velocity is the centre's (v + omega x o, o the centre
  relative to the body centroid) plus omega x (-arm_i n). The moment written per contact
  is about the sphere centre, -arm_i n x Fs; the gather adds o x F per sphere.

The pair loop is vectorised by LLVM (four pairs per instruction with AVX2): it has no branch
on the contact state (every listed pair computes a force and an open one keeps zeros), it
is compiled with numba's noalias flag (noalias.py), the contacts' vectors are column-major
and the per-pair energies are summed after the loop. Each pair writes its action and
reaction into slot rows of its own, which bodies gather in a fixed order.

Energy bookkeeping done here (Simulation.energy closes the balance):
- friction: work of slip  -<Fs> . du_slip  with du_slip = (Fs_capped - Fs_trial) / Ks,
  plus the shear spring energy |Fs|^2/(2 Ks) left when a contact opens;
- viscous: the dashpot work  -(Fn - Kn delta) <v_n> dt, booked one step later when the
  mean normal velocity over the step is known.
"""

import math

import numpy as np
from numba import njit, prange

from .noalias import NoAliasCompiler
from .reductions import chunk_start, ordered_sum
from .vector import cross, dot

# Index arrays are read through unsigned views in the hot loops: numba then skips the
# negative-index wraparound it adds to every access with a signed index (8 % of the pair
# kernel). Indices are never negative, so the view reads the same values.
UNSIGNED = np.uint64

# below this squared tilt sine turn_into_tangent_plane rescales by a series, not a root
TILT_SERIES_LIMIT = 1e-4


@njit(cache=True, error_model="numpy", inline="always")
def series_stiffness(k1, k2):
    """Contact stiffness of two linear springs in series, k1 k2 / (k1 + k2)."""
    return k1 * k2 / (k1 + k2)


@njit(cache=True, error_model="numpy", inline="always")
def linear_normal_force(overlap, normal_stiffness, normal_velocity, dashpot):
    """(elastic, total) normal force magnitudes; the total is clipped at zero (no tension)."""
    elastic = normal_stiffness * overlap
    total = elastic - dashpot * normal_velocity
    if total < 0.0:
        total = 0.0
    return elastic, total


@njit(cache=True, error_model="numpy", inline="always")
def turn_into_tangent_plane(fx, fy, fz, nx, ny, nz, twist):
    """Rotate the stored shear force into the plane normal to n.

    Projection keeps the magnitude (the force turns with the contact, it is not lost), then a
    small rotation by ``twist`` = (mean spin . n) dt about n follows the bodies' twist.

    The rescale |F| / |projection| is 1 / sqrt(1 - e) with e = (F.n)^2 / |F|^2, the squared
    sine of the tilt since the last step. A step tilts a contact by far less than 1e-2 rad,
    so the series 1 + e/2 + 3e^2/8 + 5e^3/16 (truncation below 3e-17 for e < 1e-4) replaces
    the square root, which sat on the critical path of every contact; larger tilts take the
    exact root.
    """
    magnitude_sq = fx * fx + fy * fy + fz * fz
    if magnitude_sq == 0.0:  # no stored force (a new contact): nothing to turn
        return 0.0, 0.0, 0.0
    # the reciprocal needs only the stored force, so it runs while n is still computed
    inverse_magnitude_sq = 1.0 / magnitude_sq
    fn = dot(fx, fy, fz, nx, ny, nz)
    px, py, pz = fx - fn * nx, fy - fn * ny, fz - fn * nz
    e = fn * fn * inverse_magnitude_sq
    if e < TILT_SERIES_LIMIT:
        scale = 1.0 + e * (0.5 + e * (0.375 + e * 0.3125))
    else:
        projected_sq = px * px + py * py + pz * pz
        if projected_sq == 0.0:  # a force along n has no tangential part to keep
            return 0.0, 0.0, 0.0
        scale = math.sqrt(magnitude_sq / projected_sq)
    px, py, pz = px * scale, py * scale, pz * scale
    tx, ty, tz = cross(nx, ny, nz, px, py, pz)
    return px + twist * tx, py + twist * ty, pz + twist * tz


@njit(cache=True, error_model="numpy", inline="always")
def coulomb_shear_force(fx, fy, fz, vx, vy, vz, shear_stiffness, dt, limit):
    """Incremental shear force with the Coulomb cap.

    (fx, fy, fz) is the stored force already in the tangent plane, (vx, vy, vz) the
    tangential relative velocity of i with respect to j. Returns the new force and the
    energy dissipated by slip during this step.
    """
    if limit == 0.0:  # frictionless (the box walls): no shear force, no slip work
        return 0.0, 0.0, 0.0, 0.0
    tx = fx - shear_stiffness * vx * dt
    ty = fy - shear_stiffness * vy * dt
    tz = fz - shear_stiffness * vz * dt
    trial_sq = tx * tx + ty * ty + tz * tz
    if trial_sq <= limit * limit:  # sticking, the usual case: no square root
        return tx, ty, tz, 0.0
    scale = limit / math.sqrt(trial_sq)
    sx, sy, sz = tx * scale, ty * scale, tz * scale
    # slip displacement (Fs_capped - Fs_trial)/Ks worked against the mean force of the step
    dissipated = (
        -dot(0.5 * (fx + sx), 0.5 * (fy + sy), 0.5 * (fz + sz), sx - tx, sy - ty, sz - tz)
        / shear_stiffness
    )
    return sx, sy, sz, dissipated


@njit(cache=True, error_model="numpy", inline="always")
def spin_velocity(lx, ly, lz, nx, ny, nz):
    """Velocity of a contact point relative to the sphere centre(s) due to spin, -(l x n).

    A point arm behind a centre along n (point - centre = -arm n) moves at omega x (-arm n);
    for a pair, i's point relative to j's (j's centre arm_j ahead of its point) sums to
    -(arm_i omega_i + arm_j omega_j) x n, so l = arm_i omega_i + arm_j omega_j: one cross
    product for both spheres.
    """
    cx, cy, cz = cross(lx, ly, lz, nx, ny, nz)
    return -cx, -cy, -cz


@njit(cache=True, error_model="numpy", inline="always")
def _open_contact(shear_force, force, normal_force, k, shear_stiffness):
    """Zero an opened contact; returns the shear-spring energy it held (lost to friction)."""
    f0, f1, f2 = shear_force[k, 0], shear_force[k, 1], shear_force[k, 2]
    for d in range(3):
        shear_force[k, d] = 0.0
        force[k, d] = 0.0
    normal_force[k] = 0.0
    return (f0 * f0 + f1 * f1 + f2 * f2) / (2.0 * shear_stiffness)


@njit(cache=True, error_model="numpy", inline="always")
def _dashpot_work(dashpot_force, normal_velocity, k, new_normal_velocity, dt):
    """Dissipation of the last step's dashpot force, with the mean normal velocity over that
    step (the velocity before it was stored, the one after it is the current one)."""
    return -dashpot_force[k] * 0.5 * (normal_velocity[k] + new_normal_velocity) * dt


@njit(cache=True, error_model="numpy", inline="always")
def _was_touching(normal_force, dashpot_force, shear_force, k):
    """A contact holds a force from the previous step (the dashpot may clip Fn to zero)."""
    # summed magnitudes instead of a chain of "or": no branches in the open-pair path
    held = abs(normal_force[k]) + abs(dashpot_force[k])
    return held + abs(shear_force[k, 0]) + abs(shear_force[k, 1]) + abs(shear_force[k, 2]) != 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _columns(a, start=0, stop=None):
    """The three columns of rows start:stop of an (n, 3) array, each contiguous when a is
    column-major (columns are taken before rows: numba then knows they are contiguous)."""
    return a[:, 0][start:stop], a[:, 1][start:stop], a[:, 2][start:stop]


@njit(cache=True, error_model="numpy", inline="always")
def _row(columns, k):
    return columns[0][k], columns[1][k], columns[2][k]


@njit(cache=True, error_model="numpy", inline="always")
def _set_row(columns, k, vx, vy, vz):
    columns[0][k], columns[1][k], columns[2][k] = vx, vy, vz


@njit(cache=True, error_model="numpy", inline="always")
def _vector(flat, k):
    """Row k of an (n, 3) array seen flat, as (n * 3,): a row starts at the constant stride
    3 k (2-D indexing multiplies by the row length read at run time, a slow vector multiply
    in the vectorised loop)."""
    return flat[3 * k], flat[3 * k + 1], flat[3 * k + 2]


@njit(cache=True, error_model="numpy", inline="always")
def _centre_gap(x, radius, i, j):
    """(x_i - x_j, its squared length, r_i + r_j) of spheres i and j (x seen flat)."""
    xi, yi, zi = _vector(x, i)
    xj, yj, zj = _vector(x, j)
    dx, dy, dz = xi - xj, yi - yj, zi - zj
    return dx, dy, dz, dx * dx + dy * dy + dz * dz, radius[i] + radius[j]


@njit(cache=True, error_model="numpy")
def _first_excessive_pair(x, radius, first, second, n_pairs, overlap_limit):
    """The first touching pair whose overlap exceeds the limit (same arithmetic as the loop)."""
    for p in range(n_pairs):
        i, j = first[p], second[p]
        _, _, _, distance_sq, reach = _centre_gap(x, radius, i, j)
        overlap = reach - math.sqrt(distance_sq)
        if distance_sq < reach * reach and overlap > overlap_limit * min(radius[i], radius[j]):
            return p
    return -1


@njit(cache=True, error_model="numpy", pipeline_class=NoAliasCompiler)
def _pair_force_loop(spheres_in, spin, mass, material, history, out, dt, beta, limit, start, stop):
    """The force of listed pairs start:stop, written without branches on the contact state so
    that LLVM vectorises the loop (four pairs at a time with AVX2): every pair computes a
    force, and an open one then keeps zeros. Returns the number of excessive overlaps.

    Its arguments are tuples of distinct arrays (see noalias.py). The contacts' vectors are
    passed as column tuples, each column contiguous; the spheres' and bodies' as flat arrays.
    A pair writes only rows of its own, so any split of 0:n_pairs gives the same bits.
    """
    x, radius, body, u = spheres_in
    pair_kn, pair_ks, pair_friction, first, second = material
    fs, normal_force, dashpot_force, normal_velocity = history
    force, point, force_i, force_j, torque_i, torque_j, friction_work, viscous_work = out
    excessive = 0
    # the bounds masked to 32 bits (more pairs than any memory holds) let LLVM prove the
    # indices in range; with plain start:stop it keeps the loop scalar
    for p in range(start & 0xFFFFFFFF, stop & 0xFFFFFFFF):
        i = first[p]
        j = second[p]
        dx, dy, dz, distance_sq, reach = _centre_gap(x, radius, i, j)
        touching = distance_sq < reach * reach
        distance = math.sqrt(distance_sq)
        overlap = reach - distance
        excessive += touching & (overlap > limit * min(radius[i], radius[j]))
        inverse_distance = 1.0 / distance
        nx, ny, nz = dx * inverse_distance, dy * inverse_distance, dz * inverse_distance
        # the contact point lies in the middle of the overlap: arm_i behind centre i along n,
        # arm_j ahead of centre j
        arm_i = radius[i] - 0.5 * overlap
        arm_j = radius[j] - 0.5 * overlap
        bi = body[i]
        bj = body[j]
        wix, wiy, wiz = _vector(spin, bi)
        wjx, wjy, wjz = _vector(spin, bj)
        # velocity of i's contact point relative to j's: centre velocities, then spin
        lx, ly, lz = arm_i * wix + arm_j * wjx, arm_i * wiy + arm_j * wjy, arm_i * wiz + arm_j * wjz
        sx, sy, sz = spin_velocity(lx, ly, lz, nx, ny, nz)
        uix, uiy, uiz = _vector(u, i)
        ujx, ujy, ujz = _vector(u, j)
        rvx = uix - ujx + sx
        rvy = uiy - ujy + sy
        rvz = uiz - ujz + sz
        vn = dot(rvx, rvy, rvz, nx, ny, nz)
        kn = pair_kn[p]
        ks = pair_ks[p]
        dashpot = 0.0
        if beta > 0.0:
            mi = mass[bi]
            mj = mass[bj]
            dashpot = 2.0 * beta * math.sqrt(mi * mj / (mi + mj) * kn)
        elastic, fn = linear_normal_force(overlap, kn, vn, dashpot)
        f0, f1, f2 = _row(fs, p)
        mean_spin = 0.5 * dot(wix + wjx, wiy + wjy, wiz + wjz, nx, ny, nz)
        fx, fy, fz = turn_into_tangent_plane(f0, f1, f2, nx, ny, nz, mean_spin * dt)
        mu = pair_friction[p]
        fx, fy, fz, slip = coulomb_shear_force(
            fx, fy, fz, rvx - vn * nx, rvy - vn * ny, rvz - vn * nz, ks, dt, mu * elastic
        )
        if beta > 0.0:
            if not touching:  # the last step's dashpot force is booked at its own velocity
                vn = normal_velocity[p]
            viscous_work[p] = _dashpot_work(dashpot_force, normal_velocity, p, vn, dt)
            dashpot_force[p] = fn - elastic if touching else 0.0
            normal_velocity[p] = vn
        mx, my, mz = cross(nx, ny, nz, fx, fy, fz)
        gx, gy, gz = fn * nx + fx, fn * ny + fy, fn * nz + fz
        if touching:
            xj, yj, zj = _vector(x, j)
            _set_row(point, p, xj + arm_j * nx, yj + arm_j * ny, zj + arm_j * nz)
        else:
            # an open pair holds nothing; the shear spring's energy (zero unless it has just
            # opened) is lost
            slip = (f0 * f0 + f1 * f1 + f2 * f2) / (2.0 * ks)
            fn = fx = fy = fz = gx = gy = gz = mx = my = mz = 0.0
        friction_work[p] = slip
        normal_force[p] = fn
        _set_row(fs, p, fx, fy, fz)
        _set_row(force, p, gx, gy, gz)
        # the action on i and the reaction on j, with their moments about the two centres
        # (j's centre is arm_j ahead of the point, the force on it is -F: -arm_j (n x Fs) too)
        _set_row(force_i, p, gx, gy, gz)
        _set_row(force_j, p, -gx, -gy, -gz)
        _set_row(torque_i, p, -arm_i * mx, -arm_i * my, -arm_i * mz)
        _set_row(torque_j, p, -arm_j * mx, -arm_j * my, -arm_j * mz)
    return excessive


@njit(cache=True, error_model="numpy")
def pair_loop_arrays(bodies, spheres, pairs):
    """The array arguments of _pair_force_loop, bound from the records.

    Pair p writes its action on sphere i into slot row p and the reaction on j into row
    c + p (c the capacity).
    """
    c = pairs.first.shape[0]
    slot_force, slot_torque = pairs.slot_force, pairs.slot_torque
    spheres_in = (
        spheres.position.reshape(-1),
        spheres.radius,
        spheres.body.view(UNSIGNED),
        spheres.velocity.reshape(-1),
    )
    material = (
        pairs.normal_stiffness,
        pairs.shear_stiffness,
        pairs.friction,
        pairs.first.view(UNSIGNED),
        pairs.second.view(UNSIGNED),
    )
    history = (
        _columns(pairs.shear_force),
        pairs.normal_force,
        pairs.dashpot_force,
        pairs.normal_velocity,
    )
    out = (
        _columns(pairs.force),
        _columns(pairs.point),
        _columns(slot_force, 0, c),
        _columns(slot_force, c),
        _columns(slot_torque, 0, c),
        _columns(slot_torque, c),
        pairs.friction_work,
        pairs.viscous_work,
    )
    spin = bodies.angular_velocity.reshape(-1)
    return spheres_in, spin, bodies.mass, material, history, out


@njit(cache=True, error_model="numpy", parallel=True)
def _pair_force_chunks(spheres_in, spin, mass, material, history, out, dt, beta, limit, n, chunks):
    """_pair_force_loop over 0:n split into ``chunks`` contiguous chunks, run in parallel
    (numba threads); each chunk is the vectorised loop. Returns the excessive overlaps.

    numba passes only arrays and scalars into a parallel loop, not tuples: the tuples are
    unpacked before it and rebuilt inside."""
    x, radius, body, u = spheres_in
    kn, ks, mu, first, second = material
    (s0, s1, s2), normal_force, dashpot_force, normal_velocity = history
    (f0, f1, f2), (p0, p1, p2), (a0, a1, a2), (b0, b1, b2), (c0, c1, c2), (d0, d1, d2) = out[:6]
    friction_work, viscous_work = out[6], out[7]
    excessive = np.zeros(chunks, np.int64)
    for c in prange(chunks):
        excessive[c] = _pair_force_loop(
            (x, radius, body, u),
            spin,
            mass,
            (kn, ks, mu, first, second),
            ((s0, s1, s2), normal_force, dashpot_force, normal_velocity),
            (
                (f0, f1, f2),
                (p0, p1, p2),
                (a0, a1, a2),
                (b0, b1, b2),
                (c0, c1, c2),
                (d0, d1, d2),
                friction_work,
                viscous_work,
            ),
            dt,
            beta,
            limit,
            chunk_start(n, chunks, c),
            chunk_start(n, chunks, c + 1),
        )
    return excessive.sum()


@njit(cache=True, error_model="numpy")
def sphere_sphere_forces(bodies, spheres, pairs, n_pairs, params, accumulators):
    """Forces of every listed sphere pair; returns the first excessive-overlap pair, or -1.

    With params.chunks > 1 the pairs are split into that many chunks run in parallel (the
    same bits: each pair writes its own rows). The energy each pair dissipates is summed
    after the loop, in a fixed order.
    """
    arrays = pair_loop_arrays(bodies, spheres, pairs)
    beta, limit = params.viscous_damping, params.max_overlap_ratio
    if params.chunks > 1:
        excessive = _pair_force_chunks(*arrays, params.dt, beta, limit, n_pairs, params.chunks)
    else:
        excessive = _pair_force_loop(*arrays, params.dt, beta, limit, 0, n_pairs)
    return finish_pair_forces(spheres, pairs, n_pairs, params, accumulators, excessive)


@njit(cache=True, error_model="numpy")
def finish_pair_forces(spheres, pairs, n_pairs, params, accumulators, excessive):
    """After the pair loop: the energy the pairs dissipated, summed in pair order, and the
    first pair whose overlap is excessive (-1: none; ``excessive`` the loop's count)."""
    accumulators[0] += ordered_sum(pairs.friction_work, n_pairs)
    if params.viscous_damping > 0.0:
        accumulators[2] += ordered_sum(pairs.viscous_work, n_pairs)
    if excessive == 0:
        return -1
    first, second = pairs.first.view(UNSIGNED), pairs.second.view(UNSIGNED)
    x = spheres.position.reshape(-1)
    return _first_excessive_pair(
        x, spheres.radius, first, second, n_pairs, params.max_overlap_ratio
    )


@njit(cache=True, error_model="numpy", inline="always")
def wall_contact_geometry(c, axis_u, axis_v, normal, half_u, half_v, k, px, py, pz):
    """(height above the plane of wall k, distance from its rectangle, unit normal from the
    nearest point of the rectangle to (px, py, pz)).

    Over the face the nearest point is the foot of the perpendicular: the distance is the
    height and the normal the wall's, with no root and no division (the usual case). Beyond
    an edge or a corner the nearest point is on the clamped border.
    """
    dx, dy, dz = px - c[k, 0], py - c[k, 1], pz - c[k, 2]
    u = dot(dx, dy, dz, axis_u[k, 0], axis_u[k, 1], axis_u[k, 2])
    v = dot(dx, dy, dz, axis_v[k, 0], axis_v[k, 1], axis_v[k, 2])
    height = dot(dx, dy, dz, normal[k, 0], normal[k, 1], normal[k, 2])
    hu, hv = half_u[k], half_v[k]
    if (abs(u) <= hu) & (abs(v) <= hv):  # over the face
        return height, height, normal[k, 0], normal[k, 1], normal[k, 2]
    u = min(max(u, -hu), hu)
    v = min(max(v, -hv), hv)
    ex = px - (c[k, 0] + u * axis_u[k, 0] + v * axis_v[k, 0])
    ey = py - (c[k, 1] + u * axis_u[k, 1] + v * axis_v[k, 1])
    ez = pz - (c[k, 2] + u * axis_u[k, 2] + v * axis_v[k, 2])
    distance = math.sqrt(ex * ex + ey * ey + ez * ez)
    inverse = 1.0 / distance
    return height, distance, ex * inverse, ey * inverse, ez * inverse


@njit(cache=True, error_model="numpy")
def sphere_wall_forces(bodies, spheres, walls, contacts, n_contacts, params, accumulators):
    """Forces of every listed sphere-wall pair, and the loads and work of each wall.

    Walls are one-sided over their face: a sphere whose centre is behind the face does not
    touch it. Beyond an edge the wall is touched at its edge from either side (a sphere beside
    the edge of a plate, its centre a little below the plate's plane, still presses on the
    edge: dropping that contact would release its strain energy at once).
    Returns the first contact whose overlap is excessive, or -1. Arrays are bound to local
    names before the loop, as in sphere_sphere_forces.
    """
    dt = params.dt
    beta = params.viscous_damping
    overlap_limit = params.max_overlap_ratio
    bad_contact = -1
    wall_force, wall_moment, wall_work = walls.force, walls.moment, walls.work
    wall_force[:, :] = 0.0
    wall_moment[:, :] = 0.0
    wall_centre, wall_velocity = walls.centre, walls.velocity
    axis_u, axis_v, wall_normal = walls.axis_u, walls.axis_v, walls.normal
    half_u, half_v = walls.half_u, walls.half_v
    x, radius, body = spheres.position, spheres.radius, spheres.body.view(UNSIGNED)
    contact_kn, contact_ks, contact_friction = (
        contacts.normal_stiffness,
        contacts.shear_stiffness,
        contacts.friction,
    )
    u, spin, mass = spheres.velocity, bodies.angular_velocity, bodies.mass
    sphere_of, wall_of = contacts.sphere.view(UNSIGNED), contacts.wall.view(UNSIGNED)
    fs, force, point, normal_force = (
        contacts.shear_force,
        contacts.force,
        contacts.point,
        contacts.normal_force,
    )
    torque = contacts.torque
    dashpot_force, normal_velocity = contacts.dashpot_force, contacts.normal_velocity
    friction_work = 0.0
    viscous_work = 0.0
    for k in range(n_contacts):
        s = sphere_of[k]
        w = wall_of[k]
        height, distance, nx, ny, nz = wall_contact_geometry(
            wall_centre, axis_u, axis_v, wall_normal, half_u, half_v, w, x[s, 0], x[s, 1], x[s, 2]
        )
        r = radius[s]
        ks = contact_ks[k]
        # "|" on purpose: numba turns an "or" chain into branches
        if (distance <= 0.0) | (distance >= r):  # over the face, distance is the height
            if _was_touching(normal_force, dashpot_force, fs, k):
                friction_work += _open_contact(fs, force, normal_force, k, ks)
                viscous_work += _dashpot_work(
                    dashpot_force, normal_velocity, k, normal_velocity[k], dt
                )
                dashpot_force[k] = 0.0
                for d in range(3):
                    torque[k, d] = 0.0
            continue
        overlap = r - distance
        if overlap > overlap_limit * r and bad_contact < 0:
            bad_contact = k
        arm = r - 0.5 * overlap
        cx, cy, cz = x[s, 0] - arm * nx, x[s, 1] - arm * ny, x[s, 2] - arm * nz
        b = body[s]
        wx, wy, wz = spin[b, 0], spin[b, 1], spin[b, 2]
        sx, sy, sz = spin_velocity(arm * wx, arm * wy, arm * wz, nx, ny, nz)
        rvx = u[s, 0] + sx - wall_velocity[w, 0]
        rvy = u[s, 1] + sy - wall_velocity[w, 1]
        rvz = u[s, 2] + sz - wall_velocity[w, 2]
        vn = dot(rvx, rvy, rvz, nx, ny, nz)
        kn = contact_kn[k]
        dashpot = 0.0
        if beta > 0.0:
            dashpot = 2.0 * beta * math.sqrt(mass[b] * kn)
        elastic, fn = linear_normal_force(overlap, kn, vn, dashpot)
        if beta > 0.0:
            viscous_work += _dashpot_work(dashpot_force, normal_velocity, k, vn, dt)
            dashpot_force[k] = fn - elastic
            normal_velocity[k] = vn
        mean_spin = 0.5 * dot(wx, wy, wz, nx, ny, nz)
        fx, fy, fz = turn_into_tangent_plane(
            fs[k, 0], fs[k, 1], fs[k, 2], nx, ny, nz, mean_spin * dt
        )
        mu = contact_friction[k]
        fx, fy, fz, slip = coulomb_shear_force(
            fx, fy, fz, rvx - vn * nx, rvy - vn * ny, rvz - vn * nz, ks, dt, mu * elastic
        )
        friction_work += slip
        fs[k, 0], fs[k, 1], fs[k, 2] = fx, fy, fz
        normal_force[k] = fn
        gx, gy, gz = fn * nx + fx, fn * ny + fy, fn * nz + fz
        force[k, 0], force[k, 1], force[k, 2] = gx, gy, gz
        point[k, 0], point[k, 1], point[k, 2] = cx, cy, cz
        # moment about the centre: only the shear force has an arm (-arm n x Fs)
        tx, ty, tz = cross(nx, ny, nz, fx, fy, fz)
        torque[k, 0], torque[k, 1], torque[k, 2] = -arm * tx, -arm * ty, -arm * tz
        # the wall feels the reaction; its work on the particles is F . v_wall dt
        wall_force[w, 0] -= gx
        wall_force[w, 1] -= gy
        wall_force[w, 2] -= gz
        mx, my, mz = cross(
            cx - wall_centre[w, 0], cy - wall_centre[w, 1], cz - wall_centre[w, 2], -gx, -gy, -gz
        )
        wall_moment[w, 0] += mx
        wall_moment[w, 1] += my
        wall_moment[w, 2] += mz
        wall_work[w] += (
            dot(gx, gy, gz, wall_velocity[w, 0], wall_velocity[w, 1], wall_velocity[w, 2]) * dt
        )
    accumulators[0] += friction_work
    accumulators[2] += viscous_work
    return bad_contact
