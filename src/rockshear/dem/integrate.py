"""Force gathering and time integration of rigid clumps.

Translation: leapfrog (velocity at half steps),  v(t+dt/2) = v(t-dt/2) + (F + F_d)/m dt.
Rotation: the world angular momentum L is the state (so the gyroscopic term of an
aspherical body is kept exactly and a torque-free body keeps L). The orientation is
advanced with the leapfrog scheme for asymmetric rigid bodies (Omelyan/Fincham type):

    L(t)        = L(t-dt/2) + T dt/2,          w_b(t)     = I^-1 R^T(q) L(t)
    q(t+dt/2)   = q + dt/2 q'(q, w_b(t)),      L(t+dt/2)  = L(t-dt/2) + T dt
    w_b(t+dt/2) = I^-1 R^T(q(t+dt/2)) L(t+dt/2),  q(t+dt) = q + dt q'(q(t+dt/2), w_b(t+dt/2))

with q' = 1/2 q (0, w_b) and q renormalised. The stored world spin is
w = R(q) I^-1 R^T(q) L with the new q, so (q, w, L) are consistent.

Local non-viscous damping (PFC): per degree of freedom F_d = -alpha |F| sign(v), and the
same on the torque with the angular velocity. Its dissipation is -F_d . v_mid dt with the
mid-step velocity, which is exactly what leaves the kinetic energy.
"""

import math

import numpy as np
from numba import njit, prange

from . import state as S
from .contact import UNSIGNED
from .noalias import NoAliasCompiler
from .reductions import chunk_start, largest_value, ordered_sum
from .vector import cross, inverse_norm, quaternion_rate, rotate_to_body, rotate_to_world


@njit(cache=True, error_model="numpy", inline="always")
def _add_row(loads, forces, torques, row):
    """loads + the force and torque of one row. Open contacts hold zero rows: summing them
    beats an unpredictable branch."""
    fx, fy, fz, tx, ty, tz = loads
    return (
        fx + forces[row, 0],
        fy + forces[row, 1],
        fz + forces[row, 2],
        tx + torques[row, 0],
        ty + torques[row, 1],
        tz + torques[row, 2],
    )


@njit(cache=True, error_model="numpy", inline="always")
def _add_loads(loads, forces, torques, start, stop):
    """loads + the forces and torques of rows start:stop, in order."""
    for k in range(start, stop):
        loads = _add_row(loads, forces, torques, k)
    return loads


@njit(cache=True, error_model="numpy", inline="always")
def _add_slot_loads(forces, torques, slot, start, stop):
    """The forces and torques of the slot rows slot[start:stop], summed in that order."""
    loads = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for k in range(start, stop):
        loads = _add_row(loads, forces, torques, slot[k])
    return loads


@njit(cache=True, error_model="numpy", inline="always")
def _load_arrays(pairs, wall_contacts):
    """What _sphere_loads reads, bound once before a body loop (index arrays unsigned)."""
    return (
        pairs.slot_start.view(UNSIGNED),
        pairs.slot.view(UNSIGNED),
        pairs.slot_force,
        pairs.slot_torque,
        wall_contacts.sphere_start.view(UNSIGNED),
        wall_contacts.force,
        wall_contacts.torque,
    )


@njit(cache=True, error_model="numpy", inline="always")
def _sphere_loads(arrays, s):
    """Force on sphere s and its moment about the sphere's centre: its pair slots, then its
    wall contacts, in order (``arrays`` from _load_arrays)."""
    slot_start, slot, slot_force, slot_torque, wall_start, wall_force, wall_torque = arrays
    loads = _add_slot_loads(slot_force, slot_torque, slot, slot_start[s], slot_start[s + 1])
    return _add_loads(loads, wall_force, wall_torque, wall_start[s], wall_start[s + 1])


@njit(cache=True, error_model="numpy")
def sum_body_forces(bodies, spheres, pairs, wall_contacts, gravity):
    """Gather contact forces and torques onto bodies in a fixed order (no racing scatter).

    Each contact has already written its force, and its moment about the sphere's centre,
    into slot rows of its own; each sphere's rows are listed together (pairs.slot) and
    summed here in that order. A sphere's load then adds its moment o x F about the
    centroid (o the sphere centre relative to the centroid), once per sphere instead of
    once per contact.
    """
    body_arrays = _gather_arrays(bodies, spheres)
    _gather_range(body_arrays, _load_arrays(pairs, wall_contacts), gravity, 0, bodies.mass.shape[0])


@njit(cache=True, error_model="numpy", inline="always")
def _gather_arrays(bodies, spheres):
    """What _gather_range reads and writes besides the contacts' loads."""
    return (
        bodies.first_sphere.view(UNSIGNED),
        bodies.position,
        bodies.mass,
        bodies.force,
        bodies.torque,
        spheres.position,
    )


@njit(cache=True, error_model="numpy")
def _gather_range(body_arrays, load_arrays, gravity, start, stop):
    """sum_body_forces for bodies start:stop (each body writes only its own rows)."""
    first_sphere, position, mass, body_force, body_torque, x = body_arrays
    for b in range(start, stop):
        m = mass[b]
        fx, fy, fz = m * gravity[0], m * gravity[1], m * gravity[2]
        tx, ty, tz = 0.0, 0.0, 0.0
        for s in range(first_sphere[b], first_sphere[b + 1]):
            sx, sy, sz, mx, my, mz = _sphere_loads(load_arrays, s)
            ox, oy, oz = (
                x[s, 0] - position[b, 0],
                x[s, 1] - position[b, 1],
                x[s, 2] - position[b, 2],
            )
            cx, cy, cz = cross(ox, oy, oz, sx, sy, sz)
            fx, fy, fz = fx + sx, fy + sy, fz + sz
            tx, ty, tz = tx + (mx + cx), ty + (my + cy), tz + (mz + cz)
        body_force[b, 0], body_force[b, 1], body_force[b, 2] = fx, fy, fz
        body_torque[b, 0], body_torque[b, 1], body_torque[b, 2] = tx, ty, tz


@njit(cache=True, error_model="numpy", inline="always")
def _damped(force, velocity, alpha):
    """Local damping force -alpha |F| sign(v) of one degree of freedom (sign(0) = 0). Written
    as a copysign and a select, which compile without a branch: the sign of a velocity near
    rest is unpredictable."""
    magnitude = alpha * abs(force)
    return -math.copysign(magnitude, velocity) if velocity != 0.0 else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _damped_torque(t0, t1, t2, w0, w1, w2, alpha):
    """Local damping moments against the spin (w0, w1, w2), per component."""
    return _damped(t0, w0, alpha), _damped(t1, w1, alpha), _damped(t2, w2, alpha)


@njit(cache=True, error_model="numpy", inline="always")
def _leapfrog(force, velocity, alpha, inverse_mass, dt):
    """One damped leapfrog update of one degree of freedom: (new velocity, damping loss)."""
    damping = _damped(force, velocity, alpha)
    new = velocity + (force + damping) * inverse_mass * dt
    return new, -damping * 0.5 * (velocity + new) * dt


@njit(cache=True, error_model="numpy", inline="always")
def _translate_body(position, velocity, b, f0, f1, f2, m, dt, alpha, gravity, damp_gravity):
    """Leapfrog step of body b under the force (f0, f1, f2); returns its damping loss.
    position and velocity are seen flat, (3 n,): body b's row starts at 3 b."""
    # "&" not "and": numba turns boolean chains into branches
    in_flight = (f0 == m * gravity[0]) & (f1 == m * gravity[1]) & (f2 == m * gravity[2])
    a = 0.0 if (in_flight & (not damp_gravity)) else alpha
    inverse_mass = 1.0 / m
    k = 3 * b
    v0, e0 = _leapfrog(f0, velocity[k], a, inverse_mass, dt)
    v1, e1 = _leapfrog(f1, velocity[k + 1], a, inverse_mass, dt)
    v2, e2 = _leapfrog(f2, velocity[k + 2], a, inverse_mass, dt)
    velocity[k], velocity[k + 1], velocity[k + 2] = v0, v1, v2
    position[k] += v0 * dt
    position[k + 1] += v1 * dt
    position[k + 2] += v2 * dt
    return (e0 + e1) + e2


@njit(cache=True, error_model="numpy")
def translate_bodies(bodies, dt, alpha, gravity, damp_gravity, accumulators):
    """Leapfrog translation with local damping on the unbalanced force.

    With damp_gravity False a body without contacts flies undamped (free fall is not slowed,
    which deposition needs), while a body in contact is damped on its whole unbalanced force
    as usual, so the damping still vanishes at equilibrium.
    """
    n = bodies.mass.shape[0]
    _translation_range(_translation_arrays(bodies), dt, alpha, gravity, damp_gravity, 0, n)
    accumulators[1] += ordered_sum(bodies.translation_loss, n)


@njit(cache=True, error_model="numpy", inline="always")
def _translation_arrays(bodies):
    return (
        bodies.force,
        bodies.mass,
        bodies.translation_loss,
        bodies.position.reshape(-1),
        bodies.velocity.reshape(-1),
    )


@njit(cache=True, error_model="numpy")
def _translation_range(arrays, dt, alpha, gravity, damp_gravity, start, stop):
    """translate_bodies for bodies start:stop, without the sum of the losses."""
    force, mass, loss, position, velocity = arrays
    for b in range(start, stop):
        loss[b] = _translate_body(
            position,
            velocity,
            b,
            force[b, 0],
            force[b, 1],
            force[b, 2],
            mass[b],
            dt,
            alpha,
            gravity,
            damp_gravity,
        )


@njit(cache=True, error_model="numpy", inline="always")
def _sphere_spin(l, spin, inverse_inertia, dt, t, d):
    """A single sphere: isotropic inertia, so omega = L / I exactly. From the angular
    momentum l and spin of the last half step, under the damped torque t of which d is
    damping: (new l, new spin, damping loss), all 3-tuples but the loss."""
    l0, l1, l2 = l[0] + dt * t[0], l[1] + dt * t[1], l[2] + dt * t[2]
    n0, n1, n2 = l0 * inverse_inertia, l1 * inverse_inertia, l2 * inverse_inertia
    loss = -(d[0] * (spin[0] + n0) + d[1] * (spin[1] + n1) + d[2] * (spin[2] + n2)) * 0.5 * dt
    return (l0, l1, l2), (n0, n1, n2), loss


@njit(cache=True, error_model="numpy", inline="always")
def _spin_sphere(L, w, inertia, b, dt, t0, t1, t2, d0, d1, d2):
    """_sphere_spin on body b's row of the flat arrays L, w and inertia (start 3 b);
    returns the damping loss. (Arrays, not the Bodies record: a record field read inside a
    loop costs a reference.)"""
    k = 3 * b
    l, n, loss = _sphere_spin(
        (L[k], L[k + 1], L[k + 2]),
        (w[k], w[k + 1], w[k + 2]),
        1.0 / inertia[k],
        dt,
        (t0, t1, t2),
        (d0, d1, d2),
    )
    L[k], L[k + 1], L[k + 2] = l
    w[k], w[k + 1], w[k + 2] = n
    return loss


@njit(cache=True, error_model="numpy", inline="always")
def _turn_sphere(q, w, b, dt):
    """Advance a single sphere's orientation (to first order) by its new spin. It moves no
    member and enters no force, so it is done only when tracked, as with PFC's orientation
    tracking; otherwise it stays as built. Seen flat: q's row b starts at 4 b, w's at 3 b."""
    # dq/dt = 1/2 (0, omega_world) q
    n0, n1, n2 = w[3 * b], w[3 * b + 1], w[3 * b + 2]
    k = 4 * b
    q0, q1, q2, q3 = q[k], q[k + 1], q[k + 2], q[k + 3]
    h = 0.5 * dt
    r0 = q0 - h * (n0 * q1 + n1 * q2 + n2 * q3)
    r1 = q1 + h * (n0 * q0 + n1 * q3 - n2 * q2)
    r2 = q2 + h * (n1 * q0 + n2 * q1 - n0 * q3)
    r3 = q3 + h * (n2 * q0 + n0 * q2 - n1 * q1)
    unit = inverse_norm(r0 * r0 + r1 * r1 + r2 * r2 + r3 * r3)
    q[k], q[k + 1], q[k + 2], q[k + 3] = r0 * unit, r1 * unit, r2 * unit, r3 * unit


@njit(cache=True, error_model="numpy", inline="always")
def _clump_rotation(quaternion, l, spin, inverse_inertia, dt, t, d):
    """The leapfrog rotation of a clump (see the module docstring) from its orientation,
    angular momentum and spin, under the damped torque t of which d is damping: (new
    quaternion, new l, new spin, damping loss), tuples but the loss."""
    q0, q1, q2, q3 = quaternion
    k0, k1, k2 = inverse_inertia
    # angular momentum and body angular velocity at time t
    lb0, lb1, lb2 = rotate_to_body(
        q0, q1, q2, q3, l[0] + 0.5 * dt * t[0], l[1] + 0.5 * dt * t[1], l[2] + 0.5 * dt * t[2]
    )
    r0, r1, r2, r3 = quaternion_rate(q0, q1, q2, q3, lb0 * k0, lb1 * k1, lb2 * k2)
    h0, h1 = q0 + 0.5 * dt * r0, q1 + 0.5 * dt * r1
    h2, h3 = q2 + 0.5 * dt * r2, q3 + 0.5 * dt * r3
    unit = inverse_norm(h0 * h0 + h1 * h1 + h2 * h2 + h3 * h3)
    h0, h1, h2, h3 = h0 * unit, h1 * unit, h2 * unit, h3 * unit
    l0, l1, l2 = l[0] + dt * t[0], l[1] + dt * t[1], l[2] + dt * t[2]
    # the mid-step spin seen in the mid-step orientation (second order)
    lb0, lb1, lb2 = rotate_to_body(h0, h1, h2, h3, l0, l1, l2)
    r0, r1, r2, r3 = quaternion_rate(h0, h1, h2, h3, lb0 * k0, lb1 * k1, lb2 * k2)
    q0, q1, q2, q3 = q0 + dt * r0, q1 + dt * r1, q2 + dt * r2, q3 + dt * r3
    unit = inverse_norm(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    q0, q1, q2, q3 = q0 * unit, q1 * unit, q2 * unit, q3 * unit
    # the stored spin is consistent with the stored L and q: omega = R I^-1 R^T L
    lb0, lb1, lb2 = rotate_to_body(q0, q1, q2, q3, l0, l1, l2)
    n0, n1, n2 = rotate_to_world(q0, q1, q2, q3, lb0 * k0, lb1 * k1, lb2 * k2)
    half_step_spin = (
        d[0] * 0.5 * (spin[0] + n0) + d[1] * 0.5 * (spin[1] + n1) + d[2] * 0.5 * (spin[2] + n2)
    )
    return (q0, q1, q2, q3), (l0, l1, l2), (n0, n1, n2), -(half_step_spin * dt)


@njit(cache=True, error_model="numpy", pipeline_class=NoAliasCompiler)
def _rotation_loop(torque, q, L, w, inertia, loss, first_sphere, dt, alpha, start, stop):
    """Rotation of every body, one damping loss per body; vectorised like
    _advance_single_spheres (flat, distinct arrays). A single sphere takes its closed form:
    both are computed and the body's kind selects one, so the loop has no branch. Bodies
    start:stop (masked to 32 bits, as in _advance_single_spheres: LLVM then proves the 3 b and
    4 b indices in range and vectorises)."""
    for b in range(start & 0xFFFFFFFF, stop & 0xFFFFFFFF):
        k, j = 3 * b, 4 * b
        t0, t1, t2 = torque[k], torque[k + 1], torque[k + 2]
        spin = (w[k], w[k + 1], w[k + 2])
        d = _damped_torque(t0, t1, t2, spin[0], spin[1], spin[2], alpha)
        t = (t0 + d[0], t1 + d[1], t2 + d[2])
        l = (L[k], L[k + 1], L[k + 2])
        quaternion = (q[j], q[j + 1], q[j + 2], q[j + 3])
        inverse_inertia = (1.0 / inertia[k], 1.0 / inertia[k + 1], 1.0 / inertia[k + 2])
        new_q, new_l, new_spin, body_loss = _clump_rotation(
            quaternion, l, spin, inverse_inertia, dt, t, d
        )
        sphere_l, sphere_spin, sphere_loss = _sphere_spin(l, spin, inverse_inertia[0], dt, t, d)
        if first_sphere[b + 1] - first_sphere[b] == 1:  # its orientation stays (see below)
            new_q, new_l, new_spin, body_loss = quaternion, sphere_l, sphere_spin, sphere_loss
        q[j], q[j + 1], q[j + 2], q[j + 3] = new_q
        L[k], L[k + 1], L[k + 2] = new_l
        w[k], w[k + 1], w[k + 2] = new_spin
        loss[b] = body_loss


@njit(cache=True, error_model="numpy")
def rotate_bodies(bodies, dt, alpha, accumulators, track_sphere_orientation):
    n = bodies.mass.shape[0]
    _rotation_range(_rotation_arrays(bodies), dt, alpha, track_sphere_orientation, 0, n)
    accumulators[1] += ordered_sum(bodies.rotation_loss, n)


@njit(cache=True, error_model="numpy", inline="always")
def _rotation_arrays(bodies):
    """The flat arrays of _rotation_loop."""
    return (
        bodies.torque.reshape(-1),
        bodies.quaternion.reshape(-1),
        bodies.angular_momentum.reshape(-1),
        bodies.angular_velocity.reshape(-1),
        bodies.principal_inertia.reshape(-1),
        bodies.rotation_loss,
        bodies.first_sphere.view(UNSIGNED),
    )


@njit(cache=True, error_model="numpy")
def _rotation_range(arrays, dt, alpha, track_sphere_orientation, start, stop):
    """rotate_bodies for bodies start:stop, without the sum of the losses."""
    torque, q, L, w, inertia, loss, first_sphere = arrays
    _rotation_loop(torque, q, L, w, inertia, loss, first_sphere, dt, alpha, start, stop)
    if track_sphere_orientation:
        for b in range(start, stop):
            if first_sphere[b + 1] - first_sphere[b] == 1:
                _turn_sphere(q, w, b, dt)


@njit(cache=True, error_model="numpy")
def place_member_spheres(bodies, spheres):
    """World centres and centre velocities of member spheres; returns the largest squared
    displacement since the last neighbour rebuild."""
    return _placement_range(_placement_arrays(bodies, spheres), 0, bodies.mass.shape[0])


@njit(cache=True, error_model="numpy", inline="always")
def _placement_arrays(bodies, spheres):
    return (
        bodies.quaternion,
        bodies.position,
        bodies.velocity,
        bodies.angular_velocity,
        bodies.first_sphere.view(UNSIGNED),
        spheres.offset,
        spheres.position,
        spheres.velocity,
        spheres.position_at_rebuild,
        bodies.displacement_sq,
    )


@njit(cache=True, error_model="numpy")
def _placement_range(arrays, start, stop):
    """place_member_spheres for the members of bodies start:stop."""
    q, centroid, v, w, first_sphere, offset, x, u, x0, travel_sq = arrays
    largest = 0.0
    for b in range(start, stop):
        body_largest = 0.0
        q0, q1, q2, q3 = q[b, 0], q[b, 1], q[b, 2], q[b, 3]
        for s in range(first_sphere[b], first_sphere[b + 1]):
            ox, oy, oz = rotate_to_world(q0, q1, q2, q3, offset[s, 0], offset[s, 1], offset[s, 2])
            x[s, 0] = centroid[b, 0] + ox
            x[s, 1] = centroid[b, 1] + oy
            x[s, 2] = centroid[b, 2] + oz
            # the contact kernels read the centre's velocity: one cross product per sphere,
            # not one per contact
            cx, cy, cz = cross(w[b, 0], w[b, 1], w[b, 2], ox, oy, oz)
            u[s, 0], u[s, 1], u[s, 2] = v[b, 0] + cx, v[b, 1] + cy, v[b, 2] + cz
            moved = (
                (x[s, 0] - x0[s, 0]) ** 2 + (x[s, 1] - x0[s, 1]) ** 2 + (x[s, 2] - x0[s, 2]) ** 2
            )
            if moved > body_largest:
                body_largest = moved
        travel_sq[b] = body_largest
        if body_largest > largest:
            largest = body_largest
    return largest


@njit(cache=True, error_model="numpy")
def move_walls(walls, dt):
    """Translate walls at their prescribed velocity; returns the largest travel since rebuild."""
    largest = 0.0
    for w in range(walls.centre.shape[0]):
        v0, v1, v2 = walls.velocity[w, 0], walls.velocity[w, 1], walls.velocity[w, 2]
        walls.centre[w, 0] += v0 * dt
        walls.centre[w, 1] += v1 * dt
        walls.centre[w, 2] += v2 * dt
        walls.travel_since_rebuild[w] += math.sqrt(v0 * v0 + v1 * v1 + v2 * v2) * dt
        largest = max(largest, walls.travel_since_rebuild[w])
    return largest


@njit(cache=True, error_model="numpy", inline="always")
def body_status(position, velocity, angular_momentum, b, lo, hi):
    """NOT_FINITE (position, velocity or angular momentum), else LEFT_DOMAIN, else OK.
    The arrays are seen flat: body b's row starts at 3 b."""
    # "&" and "|" on purpose: one branch per body instead of one per test
    finite = True
    outside = False
    for d in range(3):
        x = position[3 * b + d]
        finite &= math.isfinite(x) & math.isfinite(velocity[3 * b + d])
        finite &= math.isfinite(angular_momentum[3 * b + d])
        outside |= (x < lo[d]) | (x > hi[d])
    if not finite:
        return S.NOT_FINITE
    return S.LEFT_DOMAIN if outside else S.OK


@njit(cache=True, error_model="numpy", pipeline_class=NoAliasCompiler)
def _advance_single_spheres(
    body_in, motion, sphere_out, loss, dt, alpha, gravity, flags, start, stop
):
    """Translation, spin, placement and guards of n single spheres (body b is sphere b),
    vectorised: every result is per body (losses, squared travel since the rebuild), so no
    value runs across bodies. Bodies start:stop; returns the number failing a guard.

    Arrays are seen flat (row b of an (n, 3) array starts at 3 b) and distinct (see
    noalias.py); flags = (damp_gravity, domain lo, domain hi).
    """
    mass, force, torque, inertia = body_in
    position, velocity, L, w = motion
    x, u, x0, travel_sq = sphere_out
    translation_loss, rotation_loss = loss
    damp_gravity, lo, hi = flags
    failing = 0
    # the first body and the count masked to 32 bits (more bodies than any memory holds) let
    # LLVM prove that no 3 b + d index overflows; otherwise it needs a runtime check per
    # array and gives up
    first = start & 0xFFFFFFFF
    for i in range((stop - start) & 0xFFFFFFFF):
        b = first + i
        k = 3 * b
        f0, f1, f2 = force[k], force[k + 1], force[k + 2]
        t0, t1, t2 = torque[k], torque[k + 1], torque[k + 2]
        translation_loss[b] = _translate_body(
            position, velocity, b, f0, f1, f2, mass[b], dt, alpha, gravity, damp_gravity
        )
        d0, d1, d2 = _damped_torque(t0, t1, t2, w[k], w[k + 1], w[k + 2], alpha)
        rotation_loss[b] = _spin_sphere(L, w, inertia, b, dt, t0 + d0, t1 + d1, t2 + d2, d0, d1, d2)
        # the centre is the centroid and moves with it
        moved = 0.0
        for d in range(3):
            x[k + d] = position[k + d]
            u[k + d] = velocity[k + d]
            moved += (x[k + d] - x0[k + d]) ** 2
        travel_sq[b] = moved
        failing += body_status(position, velocity, L, b, lo, hi) != S.OK
    return failing


@njit(cache=True, error_model="numpy")
def first_failing_body(bodies, lo, hi):
    """(status, body) for the first body with a non-finite state or outside the domain."""
    position, velocity = bodies.position.reshape(-1), bodies.velocity.reshape(-1)
    momentum = bodies.angular_momentum.reshape(-1)
    for b in range(bodies.mass.shape[0]):
        status = body_status(position, velocity, momentum, b, lo, hi)
        if status != S.OK:
            return status, b
    return S.OK, -1


@njit(cache=True, error_model="numpy")
def single_sphere_arrays(bodies, spheres):
    """The array arguments of _advance_single_spheres, bound from the records, flat."""
    body_in = (
        bodies.mass,
        bodies.force.reshape(-1),
        bodies.torque.reshape(-1),
        bodies.principal_inertia.reshape(-1),
    )
    motion = (
        bodies.position.reshape(-1),
        bodies.velocity.reshape(-1),
        bodies.angular_momentum.reshape(-1),
        bodies.angular_velocity.reshape(-1),
    )
    sphere_out = (
        spheres.position.reshape(-1),
        spheres.velocity.reshape(-1),
        spheres.position_at_rebuild.reshape(-1),
        bodies.displacement_sq,
    )
    return body_in, motion, sphere_out, (bodies.translation_loss, bodies.rotation_loss)


@njit(cache=True, error_model="numpy")
def move_single_spheres(bodies, spheres, pairs, wall_contacts, params, accumulators):
    """sum_body_forces, translate_bodies, rotate_bodies, place_member_spheres and the guards
    for a scene of single spheres only (each body one sphere at its centroid, so body b's
    sphere is sphere b): the gather, then one vectorised pass over the bodies.

    The arithmetic is that of the separate stages, in the same order, so the trajectory is
    bit-identical (tested). Returns (largest squared displacement since rebuild, status,
    first failing body).
    """
    n = bodies.mass.shape[0]
    load_arrays = _load_arrays(pairs, wall_contacts)
    arrays = single_sphere_arrays(bodies, spheres)
    q = bodies.quaternion.reshape(-1)
    settings = (
        params.dt,
        params.local_damping,
        params.gravity,
        params.damp_gravity,
        params.domain_lo,
        params.domain_hi,
        params.track_sphere_orientation,
    )
    if params.chunks > 1:
        failing = _single_spheres_chunks(load_arrays, arrays, q, settings, n, params.chunks)
    else:
        failing = _single_sphere_range(load_arrays, arrays, q, settings, 0, n)
    accumulators[1] += ordered_sum(bodies.translation_loss, n)
    accumulators[1] += ordered_sum(bodies.rotation_loss, n)
    largest = largest_value(bodies.displacement_sq, n)
    if failing == 0:
        return largest, S.OK, -1
    # as the separate stages report it
    status, body = first_failing_body(bodies, params.domain_lo, params.domain_hi)
    return largest, status, body


@njit(cache=True, error_model="numpy")
def _single_sphere_range(load_arrays, arrays, q, settings, start, stop):
    """move_single_spheres' gather and body pass for bodies start:stop (without the sums of
    the losses); returns the number of bodies failing a guard. settings = (dt, alpha,
    gravity, damp_gravity, domain lo, domain hi, track_sphere_orientation)."""
    dt, alpha, gravity, damp_gravity, lo, hi, track = settings
    mass, body_force, body_torque = arrays[0][0], arrays[0][1], arrays[0][2]
    for b in range(start, stop):
        sx, sy, sz, t0, t1, t2 = _sphere_loads(load_arrays, b)
        m = mass[b]
        k = 3 * b
        body_force[k] = m * gravity[0] + sx
        body_force[k + 1] = m * gravity[1] + sy
        body_force[k + 2] = m * gravity[2] + sz
        body_torque[k], body_torque[k + 1], body_torque[k + 2] = t0, t1, t2
    flags = (damp_gravity, lo, hi)
    failing = _advance_single_spheres(*arrays, dt, alpha, gravity, flags, start, stop)
    if track:
        w = arrays[1][3]
        for b in range(start, stop):
            _turn_sphere(q, w, b, dt)
    return failing


@njit(cache=True, error_model="numpy", parallel=True)
def _single_spheres_chunks(load_arrays, arrays, q, settings, n, chunks):
    """_single_sphere_range over 0:n in ``chunks`` contiguous chunks, run in parallel (the
    tuples unpacked and rebuilt: numba passes only arrays and scalars into the loop)."""
    l0, l1, l2, l3, l4, l5, l6 = load_arrays
    (a0, a1, a2, a3), (b0, b1, b2, b3), (c0, c1, c2, c3), (d0, d1) = arrays
    dt, alpha, gravity, damp_gravity, lo, hi, track = settings
    failing = np.zeros(chunks, np.int64)
    for c in prange(chunks):
        failing[c] = _single_sphere_range(
            (l0, l1, l2, l3, l4, l5, l6),
            ((a0, a1, a2, a3), (b0, b1, b2, b3), (c0, c1, c2, c3), (d0, d1)),
            q,
            (dt, alpha, gravity, damp_gravity, lo, hi, track),
            chunk_start(n, chunks, c),
            chunk_start(n, chunks, c + 1),
        )
    return failing.sum()


@njit(cache=True, error_model="numpy")
def _failing_bodies(translation, rotation, lo, hi, start, stop):
    """How many of bodies start:stop fail a guard (body_status), from the arrays of the
    translation and the rotation."""
    position, velocity, momentum = translation[3], translation[4], rotation[2]
    failing = 0
    for b in range(start, stop):
        failing += body_status(position, velocity, momentum, b, lo, hi) != S.OK
    return failing


@njit(cache=True, error_model="numpy")
def _clump_range(arrays, settings, start, stop):
    """The body passes of a clump scene for bodies start:stop: gather, translation,
    rotation, member placement (each body reads and writes only its own rows, and its
    spheres'), then the guards; returns the largest squared displacement since the rebuild
    among them and the number failing a guard. settings = (dt, alpha, gravity,
    damp_gravity, track_sphere_orientation, domain lo, domain hi)."""
    gather, loads, translation, rotation, placement = arrays
    dt, alpha, gravity, damp_gravity, track, lo, hi = settings
    _gather_range(gather, loads, gravity, start, stop)
    _translation_range(translation, dt, alpha, gravity, damp_gravity, start, stop)
    _rotation_range(rotation, dt, alpha, track, start, stop)
    largest = _placement_range(placement, start, stop)
    return largest, _failing_bodies(translation, rotation, lo, hi, start, stop)


@njit(cache=True, error_model="numpy", parallel=True)
def _clump_chunks(arrays, settings, n, chunks):
    """_clump_range over 0:n in ``chunks`` contiguous chunks, run in parallel (tuples
    unpacked and rebuilt, as in _single_spheres_chunks); returns the largest squared
    displacement and the number of bodies failing a guard."""
    gather, loads, translation, rotation, placement = arrays
    g0, g1, g2, g3, g4, g5 = gather
    l0, l1, l2, l3, l4, l5, l6 = loads
    t0, t1, t2, t3, t4 = translation
    r0, r1, r2, r3, r4, r5, r6 = rotation
    p0, p1, p2, p3, p4, p5, p6, p7, p8, p9 = placement
    dt, alpha, gravity, damp_gravity, track, lo, hi = settings
    largest = np.zeros(chunks)
    failing = np.zeros(chunks, np.int64)
    for c in prange(chunks):
        largest[c], failing[c] = _clump_range(
            (
                (g0, g1, g2, g3, g4, g5),
                (l0, l1, l2, l3, l4, l5, l6),
                (t0, t1, t2, t3, t4),
                (r0, r1, r2, r3, r4, r5, r6),
                (p0, p1, p2, p3, p4, p5, p6, p7, p8, p9),
            ),
            (dt, alpha, gravity, damp_gravity, track, lo, hi),
            chunk_start(n, chunks, c),
            chunk_start(n, chunks, c + 1),
        )
    return largest.max(), failing.sum()


@njit(cache=True, error_model="numpy")
def move_clumps_in_parallel(bodies, spheres, pairs, wall_contacts, params, accumulators):
    """sum_body_forces, translate_bodies, rotate_bodies, place_member_spheres and the guards
    in params.chunks chunks of bodies run in parallel: the same arithmetic per body, the
    losses summed afterwards in the same order, so the same bits. Returns (the largest
    squared displacement since the rebuild, status, first failing body), as
    move_single_spheres."""
    n = bodies.mass.shape[0]
    arrays, settings = clump_pass_arrays(bodies, spheres, pairs, wall_contacts, params)
    largest, failing = _clump_chunks(arrays, settings, n, params.chunks)
    status, body = finish_clump_pass(bodies, params, accumulators, failing)
    return largest, status, body


@njit(cache=True, error_model="numpy")
def clump_pass_arrays(bodies, spheres, pairs, wall_contacts, params):
    """The arrays and settings of _clump_range (gather, loads, translation, rotation,
    placement; dt, damping, gravity, orientation tracking, domain)."""
    arrays = (
        _gather_arrays(bodies, spheres),
        _load_arrays(pairs, wall_contacts),
        _translation_arrays(bodies),
        _rotation_arrays(bodies),
        _placement_arrays(bodies, spheres),
    )
    settings = (
        params.dt,
        params.local_damping,
        params.gravity,
        params.damp_gravity,
        params.track_sphere_orientation,
        params.domain_lo,
        params.domain_hi,
    )
    return arrays, settings


@njit(cache=True, error_model="numpy")
def finish_clump_pass(bodies, params, accumulators, failing):
    """After the chunks of the clump pass: the damping losses summed in body order, and
    (status, first failing body) when ``failing`` bodies failed a guard."""
    n = bodies.mass.shape[0]
    accumulators[1] += ordered_sum(bodies.translation_loss, n)
    accumulators[1] += ordered_sum(bodies.rotation_loss, n)
    if failing == 0:
        return S.OK, -1
    return first_failing_body(bodies, params.domain_lo, params.domain_hi)
