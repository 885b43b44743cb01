"""The linear contact model (PFC style) and the contact-force stage of a step.

Symbols (per contact between sphere i and partner j, n the unit normal from j to i):

- overlap  delta = r_i + r_j - |x_i - x_j|   (sphere-wall: r_i - distance to the wall)
- stiffness in series  K = k_i k_j / (k_i + k_j)  (same rule for kn and ks)
- normal force  Fn = Kn delta - c_n v_n,  no tension (Fn >= 0); the optional dashpot has
  c_n = 2 beta sqrt(m_eff Kn) with beta the critical damping ratio
- shear force, incremental: the stored force is first turned into the current tangent
  plane (projection with its magnitude kept, plus the twist of the mean body spin about
  n), then  Fs <- Fs - Ks v_t dt, capped by Coulomb  |Fs| <= mu Fn_elastic, mu = min(mu_i, mu_j)

Energy bookkeeping done here (see engine.energy_terms for the balance):
- friction: work of slip  -<Fs> . du_slip  with du_slip = (Fs_capped - Fs_trial) / Ks,
  plus the shear spring energy |Fs|^2/(2 Ks) left when a contact opens;
- viscous: the dashpot work  -(Fn - Kn delta) <v_n> dt, booked one step later when the
  mean normal velocity over the step is known.
"""

import math

from numba import njit

from .vector import cross, dot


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
    """
    magnitude_sq = fx * fx + fy * fy + fz * fz
    fn = dot(fx, fy, fz, nx, ny, nz)
    px, py, pz = fx - fn * nx, fy - fn * ny, fz - fn * nz
    projected_sq = px * px + py * py + pz * pz
    if projected_sq == 0.0:  # no stored force (or one along n): nothing to turn
        return 0.0, 0.0, 0.0
    scale = math.sqrt(magnitude_sq / projected_sq)  # one root: |F| / |projection|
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
def contact_point_velocity(bodies, b, px, py, pz):
    """Velocity of the material point (px, py, pz) of body b."""
    rx = px - bodies.position[b, 0]
    ry = py - bodies.position[b, 1]
    rz = pz - bodies.position[b, 2]
    w = bodies.angular_velocity
    cx, cy, cz = cross(w[b, 0], w[b, 1], w[b, 2], rx, ry, rz)
    v = bodies.velocity
    return v[b, 0] + cx, v[b, 1] + cy, v[b, 2] + cz


@njit(cache=True, error_model="numpy", inline="always")
def _open_contact(contacts, k, shear_stiffness):
    """Zero an opened contact; returns the shear-spring energy it held (lost to friction)."""
    f0, f1, f2 = contacts.shear_force[k, 0], contacts.shear_force[k, 1], contacts.shear_force[k, 2]
    for d in range(3):
        contacts.shear_force[k, d] = 0.0
        contacts.force[k, d] = 0.0
    contacts.normal_force[k] = 0.0
    return (f0 * f0 + f1 * f1 + f2 * f2) / (2.0 * shear_stiffness)


@njit(cache=True, error_model="numpy", inline="always")
def _dashpot_work(contacts, k, normal_velocity, dt):
    """Dissipation of the last step's dashpot force, with the mean normal velocity over that
    step (the velocity before it was stored, the one after it is the current one)."""
    return -contacts.dashpot_force[k] * 0.5 * (contacts.normal_velocity[k] + normal_velocity) * dt


@njit(cache=True, error_model="numpy", inline="always")
def moment_about_centroid(bodies, b, cx, cy, cz, fx, fy, fz):
    """Moment about body b's centroid of the force (fx, fy, fz) acting at (cx, cy, cz)."""
    p = bodies.position
    return cross(cx - p[b, 0], cy - p[b, 1], cz - p[b, 2], fx, fy, fz)


@njit(cache=True, error_model="numpy", inline="always")
def _write_slot(pairs, slot, bodies, b, cx, cy, cz, fx, fy, fz):
    """A force on a sphere of body b at (cx, cy, cz), and its moment about b's centroid."""
    pairs.slot_force[slot, 0], pairs.slot_force[slot, 1], pairs.slot_force[slot, 2] = fx, fy, fz
    tx, ty, tz = moment_about_centroid(bodies, b, cx, cy, cz, fx, fy, fz)
    pairs.slot_torque[slot, 0], pairs.slot_torque[slot, 1], pairs.slot_torque[slot, 2] = tx, ty, tz


@njit(cache=True, error_model="numpy", inline="always")
def _was_touching(contacts, k):
    """A contact holds a force from the previous step (the dashpot may clip Fn to zero)."""
    fs = contacts.shear_force
    # summed magnitudes instead of a chain of "or": no branches in the open-pair path
    held = abs(contacts.normal_force[k]) + abs(contacts.dashpot_force[k])
    return held + abs(fs[k, 0]) + abs(fs[k, 1]) + abs(fs[k, 2]) != 0.0


@njit(cache=True, error_model="numpy")
def sphere_sphere_forces(bodies, spheres, pairs, n_pairs, params, accumulators):
    """Forces of every listed sphere pair; returns the first excessive-overlap pair, or -1."""
    dt = params.dt
    beta = params.viscous_damping
    bad_pair = -1
    x, radius, body = spheres.position, spheres.radius, spheres.body
    w = bodies.angular_velocity
    fs = pairs.shear_force
    friction_work = 0.0
    viscous_work = 0.0
    for p in range(n_pairs):
        i = pairs.first[p]
        j = pairs.second[p]
        dx = x[i, 0] - x[j, 0]
        dy = x[i, 1] - x[j, 1]
        dz = x[i, 2] - x[j, 2]
        distance_sq = dx * dx + dy * dy + dz * dz
        reach = radius[i] + radius[j]
        if distance_sq >= reach * reach:
            if _was_touching(pairs, p):
                # the shear spring's energy is lost when the contact opens
                ks = series_stiffness(spheres.shear_stiffness[i], spheres.shear_stiffness[j])
                friction_work += _open_contact(pairs, p, ks)
                viscous_work += _dashpot_work(pairs, p, pairs.normal_velocity[p], dt)
                pairs.dashpot_force[p] = 0.0
                for slot in (pairs.slot_of_first[p], pairs.slot_of_second[p]):
                    for d in range(3):
                        pairs.slot_force[slot, d] = 0.0
                        pairs.slot_torque[slot, d] = 0.0
            continue
        distance = math.sqrt(distance_sq)
        overlap = reach - distance
        if overlap > params.max_overlap_ratio * min(radius[i], radius[j]) and bad_pair < 0:
            bad_pair = p
        inverse_distance = 1.0 / distance
        nx, ny, nz = dx * inverse_distance, dy * inverse_distance, dz * inverse_distance
        # contact point in the middle of the overlap
        arm = radius[j] - 0.5 * overlap
        cx, cy, cz = x[j, 0] + arm * nx, x[j, 1] + arm * ny, x[j, 2] + arm * nz
        bi = body[i]
        bj = body[j]
        vix, viy, viz = contact_point_velocity(bodies, bi, cx, cy, cz)
        vjx, vjy, vjz = contact_point_velocity(bodies, bj, cx, cy, cz)
        rvx, rvy, rvz = vix - vjx, viy - vjy, viz - vjz
        vn = dot(rvx, rvy, rvz, nx, ny, nz)
        kn = series_stiffness(spheres.normal_stiffness[i], spheres.normal_stiffness[j])
        ks = series_stiffness(spheres.shear_stiffness[i], spheres.shear_stiffness[j])
        dashpot = 0.0
        if beta > 0.0:
            mi = bodies.mass[bi]
            mj = bodies.mass[bj]
            dashpot = 2.0 * beta * math.sqrt(mi * mj / (mi + mj) * kn)
        elastic, fn = linear_normal_force(overlap, kn, vn, dashpot)
        if beta > 0.0:
            viscous_work += _dashpot_work(pairs, p, vn, dt)
            pairs.dashpot_force[p] = fn - elastic
            pairs.normal_velocity[p] = vn
        spin = 0.5 * (
            dot(w[bi, 0], w[bi, 1], w[bi, 2], nx, ny, nz)
            + dot(w[bj, 0], w[bj, 1], w[bj, 2], nx, ny, nz)
        )
        fx, fy, fz = turn_into_tangent_plane(fs[p, 0], fs[p, 1], fs[p, 2], nx, ny, nz, spin * dt)
        mu = min(spheres.friction[i], spheres.friction[j])
        fx, fy, fz, slip = coulomb_shear_force(
            fx, fy, fz, rvx - vn * nx, rvy - vn * ny, rvz - vn * nz, ks, dt, mu * elastic
        )
        friction_work += slip
        fs[p, 0], fs[p, 1], fs[p, 2] = fx, fy, fz
        pairs.normal_force[p] = fn
        gx, gy, gz = fn * nx + fx, fn * ny + fy, fn * nz + fz
        pairs.force[p, 0], pairs.force[p, 1], pairs.force[p, 2] = gx, gy, gz
        pairs.point[p, 0], pairs.point[p, 1], pairs.point[p, 2] = cx, cy, cz
        _write_slot(pairs, pairs.slot_of_first[p], bodies, bi, cx, cy, cz, gx, gy, gz)
        _write_slot(pairs, pairs.slot_of_second[p], bodies, bj, cx, cy, cz, -gx, -gy, -gz)
    accumulators[0] += friction_work
    accumulators[2] += viscous_work
    return bad_pair


@njit(cache=True, error_model="numpy", inline="always")
def nearest_point_on_wall(walls, k, px, py, pz):
    """Nearest point of the rectangle k to (px, py, pz) and the signed normal distance."""
    c = walls.centre
    dx, dy, dz = px - c[k, 0], py - c[k, 1], pz - c[k, 2]
    u = dot(dx, dy, dz, walls.axis_u[k, 0], walls.axis_u[k, 1], walls.axis_u[k, 2])
    v = dot(dx, dy, dz, walls.axis_v[k, 0], walls.axis_v[k, 1], walls.axis_v[k, 2])
    height = dot(dx, dy, dz, walls.normal[k, 0], walls.normal[k, 1], walls.normal[k, 2])
    u = min(max(u, -walls.half_u[k]), walls.half_u[k])
    v = min(max(v, -walls.half_v[k]), walls.half_v[k])
    qx = c[k, 0] + u * walls.axis_u[k, 0] + v * walls.axis_v[k, 0]
    qy = c[k, 1] + u * walls.axis_u[k, 1] + v * walls.axis_v[k, 1]
    qz = c[k, 2] + u * walls.axis_u[k, 2] + v * walls.axis_v[k, 2]
    return qx, qy, qz, height


@njit(cache=True, error_model="numpy")
def sphere_wall_forces(bodies, spheres, walls, contacts, n_contacts, params, accumulators):
    """Forces of every listed sphere-wall pair, and the loads and work of each wall.

    Walls are one-sided: a sphere whose centre is behind the wall plane does not touch it.
    Returns the first contact whose overlap is excessive, or -1.
    """
    dt = params.dt
    beta = params.viscous_damping
    bad_contact = -1
    walls.force[:, :] = 0.0
    walls.moment[:, :] = 0.0
    x = spheres.position
    friction_work = 0.0
    viscous_work = 0.0
    for k in range(n_contacts):
        s = contacts.sphere[k]
        w = contacts.wall[k]
        qx, qy, qz, height = nearest_point_on_wall(walls, w, x[s, 0], x[s, 1], x[s, 2])
        dx, dy, dz = x[s, 0] - qx, x[s, 1] - qy, x[s, 2] - qz
        distance_sq = dx * dx + dy * dy + dz * dz
        r = spheres.radius[s]
        ks = series_stiffness(spheres.shear_stiffness[s], walls.shear_stiffness[w])
        # "|" on purpose: numba turns an "or" chain into branches
        if (height <= 0.0) | (distance_sq >= r * r) | (distance_sq == 0.0):
            if _was_touching(contacts, k):
                friction_work += _open_contact(contacts, k, ks)
                viscous_work += _dashpot_work(contacts, k, contacts.normal_velocity[k], dt)
                contacts.dashpot_force[k] = 0.0
                for d in range(3):
                    contacts.torque[k, d] = 0.0
            continue
        distance = math.sqrt(distance_sq)
        overlap = r - distance
        if overlap > params.max_overlap_ratio * r and bad_contact < 0:
            bad_contact = k
        nx, ny, nz = dx / distance, dy / distance, dz / distance
        arm = r - 0.5 * overlap
        cx, cy, cz = x[s, 0] - arm * nx, x[s, 1] - arm * ny, x[s, 2] - arm * nz
        b = spheres.body[s]
        vx, vy, vz = contact_point_velocity(bodies, b, cx, cy, cz)
        wv = walls.velocity
        rvx, rvy, rvz = vx - wv[w, 0], vy - wv[w, 1], vz - wv[w, 2]
        vn = dot(rvx, rvy, rvz, nx, ny, nz)
        kn = series_stiffness(spheres.normal_stiffness[s], walls.normal_stiffness[w])
        dashpot = 0.0
        if beta > 0.0:
            dashpot = 2.0 * beta * math.sqrt(bodies.mass[b] * kn)
        elastic, fn = linear_normal_force(overlap, kn, vn, dashpot)
        if beta > 0.0:
            viscous_work += _dashpot_work(contacts, k, vn, dt)
            contacts.dashpot_force[k] = fn - elastic
            contacts.normal_velocity[k] = vn
        av = bodies.angular_velocity
        spin = 0.5 * dot(av[b, 0], av[b, 1], av[b, 2], nx, ny, nz)
        fs = contacts.shear_force
        fx, fy, fz = turn_into_tangent_plane(fs[k, 0], fs[k, 1], fs[k, 2], nx, ny, nz, spin * dt)
        mu = min(spheres.friction[s], walls.friction[w])
        fx, fy, fz, slip = coulomb_shear_force(
            fx, fy, fz, rvx - vn * nx, rvy - vn * ny, rvz - vn * nz, ks, dt, mu * elastic
        )
        friction_work += slip
        fs[k, 0], fs[k, 1], fs[k, 2] = fx, fy, fz
        contacts.normal_force[k] = fn
        gx, gy, gz = fn * nx + fx, fn * ny + fy, fn * nz + fz
        contacts.force[k, 0], contacts.force[k, 1], contacts.force[k, 2] = gx, gy, gz
        contacts.point[k, 0], contacts.point[k, 1], contacts.point[k, 2] = cx, cy, cz
        tx, ty, tz = moment_about_centroid(bodies, b, cx, cy, cz, gx, gy, gz)
        contacts.torque[k, 0], contacts.torque[k, 1], contacts.torque[k, 2] = tx, ty, tz
        # the wall feels the reaction; its work on the particles is F . v_wall dt
        walls.force[w, 0] -= gx
        walls.force[w, 1] -= gy
        walls.force[w, 2] -= gz
        mx, my, mz = cross(
            cx - walls.centre[w, 0], cy - walls.centre[w, 1], cz - walls.centre[w, 2], -gx, -gy, -gz
        )
        walls.moment[w, 0] += mx
        walls.moment[w, 1] += my
        walls.moment[w, 2] += mz
        walls.work[w] += dot(gx, gy, gz, wv[w, 0], wv[w, 1], wv[w, 2]) * dt
    accumulators[0] += friction_work
    accumulators[2] += viscous_work
    return bad_contact
