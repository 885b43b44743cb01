"""Force gathering and time integration of rigid clumps.

Translation: leapfrog (velocity at half steps),  v(t+dt/2) = v(t-dt/2) + (F + F_d)/m dt.
Rotation: the world angular momentum L is the state (so the gyroscopic term of an
aspherical body is kept exactly and a torque-free body keeps L). The orientation is
advanced with the leapfrog scheme for asymmetric rigid bodies (Omelyan/Fincham type):

    L(t)       = L(t-dt/2) + T dt/2,      w_b(t)      = I^-1 R^T(q) L(t)
    q(t+dt/2)  = q + dt/2 q'(q, w_b(t)),  L(t+dt/2)   = L(t-dt/2) + T dt
    w_b(t+dt/2)= I^-1 R^T(q) L(t+dt/2),   q(t+dt)     = q + dt q'(q(t+dt/2), w_b(t+dt/2))

with q' = 1/2 q (0, w_b) and q renormalised.

Local non-viscous damping (PFC): per degree of freedom F_d = -alpha |F| sign(v), and the
same on the torque with the angular velocity. Its dissipation is -F_d . v_mid dt with the
mid-step velocity, which is exactly what leaves the kinetic energy.
"""

import math

from numba import njit

from .vector import cross, quaternion_rate, rotate_to_body, rotate_to_world


@njit(cache=True)
def sum_body_forces(bodies, spheres, pairs, wall_contacts, gravity):
    """Gather contact forces and torques onto bodies in a fixed order (no racing scatter)."""
    n = bodies.mass.shape[0]
    for b in range(n):
        m = bodies.mass[b]
        fx, fy, fz = m * gravity[0], m * gravity[1], m * gravity[2]
        tx = ty = tz = 0.0
        xb, yb, zb = bodies.position[b, 0], bodies.position[b, 1], bodies.position[b, 2]
        for s in range(bodies.first_sphere[b], bodies.first_sphere[b + 1]):
            for k in range(pairs.adjacency_start[s], pairs.adjacency_start[s + 1]):
                p = pairs.adjacency[k]
                if pairs.normal_force[p] == 0.0:
                    continue
                sign = 1.0 if pairs.first[p] == s else -1.0
                gx = sign * pairs.force[p, 0]
                gy = sign * pairs.force[p, 1]
                gz = sign * pairs.force[p, 2]
                fx += gx
                fy += gy
                fz += gz
                cx, cy, cz = cross(
                    pairs.point[p, 0] - xb,
                    pairs.point[p, 1] - yb,
                    pairs.point[p, 2] - zb,
                    gx,
                    gy,
                    gz,
                )
                tx += cx
                ty += cy
                tz += cz
            for k in range(wall_contacts.sphere_start[s], wall_contacts.sphere_start[s + 1]):
                if wall_contacts.normal_force[k] == 0.0:
                    continue
                gx = wall_contacts.force[k, 0]
                gy = wall_contacts.force[k, 1]
                gz = wall_contacts.force[k, 2]
                fx += gx
                fy += gy
                fz += gz
                pt = wall_contacts.point
                cx, cy, cz = cross(pt[k, 0] - xb, pt[k, 1] - yb, pt[k, 2] - zb, gx, gy, gz)
                tx += cx
                ty += cy
                tz += cz
        bodies.force[b, 0], bodies.force[b, 1], bodies.force[b, 2] = fx, fy, fz
        bodies.torque[b, 0], bodies.torque[b, 1], bodies.torque[b, 2] = tx, ty, tz


@njit(cache=True, inline="always")
def _damped(force, velocity, alpha):
    """Local damping force -alpha |F| sign(v) of one degree of freedom."""
    if velocity > 0.0:
        return -alpha * abs(force)
    if velocity < 0.0:
        return alpha * abs(force)
    return 0.0


@njit(cache=True)
def translate_bodies(bodies, dt, alpha, gravity, damp_gravity, accumulators):
    """Leapfrog translation; with damp_gravity False the damping sees contact forces only
    (free fall is then not slowed, which deposition needs)."""
    dissipated = 0.0
    undamped = 0.0 if damp_gravity else 1.0
    for b in range(bodies.mass.shape[0]):
        inverse_mass = 1.0 / bodies.mass[b]
        for d in range(3):
            f = bodies.force[b, d]
            v = bodies.velocity[b, d]
            fd = _damped(f - undamped * bodies.mass[b] * gravity[d], v, alpha)
            v_new = v + (f + fd) * inverse_mass * dt
            dissipated -= fd * 0.5 * (v + v_new) * dt
            bodies.velocity[b, d] = v_new
            bodies.position[b, d] += v_new * dt
    accumulators[1] += dissipated


@njit(cache=True)
def rotate_bodies(bodies, dt, alpha, accumulators):
    dissipated = 0.0
    for b in range(bodies.mass.shape[0]):
        q = bodies.quaternion[b]
        inertia = bodies.principal_inertia[b]
        L = bodies.angular_momentum[b]
        w = bodies.angular_velocity[b]
        t0 = bodies.torque[b, 0]
        t1 = bodies.torque[b, 1]
        t2 = bodies.torque[b, 2]
        d0, d1, d2 = _damped(t0, w[0], alpha), _damped(t1, w[1], alpha), _damped(t2, w[2], alpha)
        t0, t1, t2 = t0 + d0, t1 + d1, t2 + d2
        # angular momentum and body angular velocity at time t
        lb0, lb1, lb2 = rotate_to_body(
            q, L[0] + 0.5 * dt * t0, L[1] + 0.5 * dt * t1, L[2] + 0.5 * dt * t2
        )
        r0, r1, r2, r3 = quaternion_rate(
            q[0], q[1], q[2], q[3], lb0 / inertia[0], lb1 / inertia[1], lb2 / inertia[2]
        )
        h0 = q[0] + 0.5 * dt * r0
        h1 = q[1] + 0.5 * dt * r1
        h2 = q[2] + 0.5 * dt * r2
        h3 = q[3] + 0.5 * dt * r3
        L[0] += dt * t0
        L[1] += dt * t1
        L[2] += dt * t2
        lb0, lb1, lb2 = rotate_to_body(q, L[0], L[1], L[2])
        o0, o1, o2 = lb0 / inertia[0], lb1 / inertia[1], lb2 / inertia[2]
        r0, r1, r2, r3 = quaternion_rate(h0, h1, h2, h3, o0, o1, o2)
        q0 = q[0] + dt * r0
        q1 = q[1] + dt * r1
        q2 = q[2] + dt * r2
        q3 = q[3] + dt * r3
        norm = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
        q[0], q[1], q[2], q[3] = q0 / norm, q1 / norm, q2 / norm, q3 / norm
        w_new0, w_new1, w_new2 = rotate_to_world(q, o0, o1, o2)
        dissipated -= (
            d0 * 0.5 * (w[0] + w_new0) + d1 * 0.5 * (w[1] + w_new1) + d2 * 0.5 * (w[2] + w_new2)
        ) * dt
        w[0], w[1], w[2] = w_new0, w_new1, w_new2
    accumulators[1] += dissipated


@njit(cache=True)
def place_member_spheres(bodies, spheres):
    """World centres of member spheres; returns the largest squared displacement since rebuild."""
    largest = 0.0
    for b in range(bodies.mass.shape[0]):
        q = bodies.quaternion[b]
        for s in range(bodies.first_sphere[b], bodies.first_sphere[b + 1]):
            ox, oy, oz = rotate_to_world(
                q, spheres.offset[s, 0], spheres.offset[s, 1], spheres.offset[s, 2]
            )
            x = bodies.position[b, 0] + ox
            y = bodies.position[b, 1] + oy
            z = bodies.position[b, 2] + oz
            spheres.position[s, 0], spheres.position[s, 1], spheres.position[s, 2] = x, y, z
            r0 = spheres.position_at_rebuild[s]
            moved = (x - r0[0]) ** 2 + (y - r0[1]) ** 2 + (z - r0[2]) ** 2
            if moved > largest:
                largest = moved
    return largest


@njit(cache=True)
def move_walls(walls, dt):
    """Translate walls at their prescribed velocity; returns the largest travel since rebuild."""
    largest = 0.0
    for w in range(walls.centre.shape[0]):
        v = walls.velocity[w]
        walls.centre[w, 0] += v[0] * dt
        walls.centre[w, 1] += v[1] * dt
        walls.centre[w, 2] += v[2] * dt
        walls.travel_since_rebuild[w] += math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2) * dt
        largest = max(largest, walls.travel_since_rebuild[w])
    return largest
