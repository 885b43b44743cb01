"""The step loop and the Simulation object that drives it.

One step, in order (read ``advance`` top to bottom):

1. rebuild the neighbour lists if the skin criterion asked for it,
2. sphere-sphere contact forces,
3. sphere-wall contact forces (and wall loads and work),
4. gather forces and torques onto bodies (gravity included),
5. integrate translation and rotation (local damping),
6. place member spheres (centres and centre velocities), move walls, check the rebuild
   criterion and the guards.

A scene of single spheres (each body one sphere at its centroid) runs 4-6 as one pass,
``move_single_spheres``, with the same arithmetic in the same order (bit-identical, tested).

With ``threads`` > 1 the pair loop (2) and the body passes and guards (4-6) run in
contiguous chunks of contacts or bodies, each chunk the serial, vectorised loop. Clump scenes
step as a team (dem/team.py: Python threads running one kernel per call, meeting at
barriers between the stages, the wall loop on thread 0 beside its share of pairs);
single-sphere scenes on numba threads (``parallel=True`` kernels over the chunks). The
rebuild and the reductions stay serial. The serial kernels are untouched at ``threads=1``,
and any chunking gives the same bits (tests/dem/test_threads.py).

Kernels are compiled with ``error_model="numpy"``: a division by zero gives inf/nan, which
the non-finite guard reports, so no Python-style check runs on every division. The hot loops
keep to these rules (their costs: docs/engine.md):

- every array is bound to a local name before the loop: a record field read inside it costs
  an atomic reference-count update per contact;
- index arrays are read through unsigned views (no negative-index wraparound);
- the pair force loop, the rotation and the single-sphere body pass are vectorised, four
  contacts or bodies per instruction (contact.py says how; noalias.py);
- contacts carry their combined material, so a step combines nothing;
- contacts read each sphere centre's velocity (set once per sphere when the spheres are
  placed) and write moments about the sphere centre (the gather adds o x F once per
  sphere), so a contact takes one cross product for the spin instead of four;
- fused multiply-adds are explicit (``vector.fma``) and ``fastmath`` is off: it lets a
  freshly compiled loop and the same loop loaded from numba's cache round differently, and
  a rerun must be bit-identical.

The loop runs inside numba for many steps at once; it stops early with a status code when a
guard trips or a contact list outgrows its arrays, and ``Simulation.run`` turns that into a
grown array (and goes on) or a clear ``SimulationError``.
"""

import contextlib
import math

import numba
import numpy as np
from numba import njit

from . import state as S
from .contact import (
    sphere_sphere_forces,
    sphere_wall_forces,
    wall_contact_geometry,
)
from .integrate import (
    first_failing_body,
    move_clumps_in_parallel,
    move_single_spheres,
    move_walls,
    place_member_spheres,
    rotate_bodies,
    sum_body_forces,
    translate_bodies,
)
from .neighbours import rebuild_neighbour_lists
from .ordering import cell_order, renumber_bodies
from .timestep import STABILITY_BOUND, critical_time_step

# a team costs about 0.2 ms to start and end a call (2 threads, 2-vCPU host): calls of one
# step, as the consolidation's servo takes them from Python, ran 2 times slower as a team
# than with the fork-and-join kernels, and calls of 10 steps as fast (docs/benchmarks.md)
TEAM_MIN_STEPS = 64


class SimulationError(RuntimeError):
    """A guard of the step loop tripped: the message names the step, the body and the cause."""


@njit(cache=True, error_model="numpy")
def place_members_before_steps(bodies, spheres, params, counters, accumulators):
    """The member spheres placed on their bodies, which Python may have moved or spun
    between calls, and a rebuild asked for if that moved them past the skin."""
    moved = math.sqrt(place_member_spheres(bodies, spheres))
    if moved + accumulators[S.RADIUS_GROWTH] > 0.5 * params.skin:
        counters[S.NEED_REBUILD] = 1


@njit(cache=True, error_model="numpy")
def advance(bodies, spheres, walls, pairs, wall_contacts, params, counters, accumulators, n_steps):
    """Run up to n_steps steps; returns the number done (fewer when counters[STATUS] != OK)."""
    place_members_before_steps(bodies, spheres, params, counters, accumulators)
    return step_loop(
        bodies, spheres, walls, pairs, wall_contacts, params, counters, accumulators, n_steps
    )


@njit(cache=True, error_model="numpy")
def rebuild_if_asked(spheres, walls, pairs, wall_contacts, params, counters, accumulators):
    """The neighbour lists rebuilt if the last step asked for it; False when a contact array
    is too small (the status then says which, and STATUS_EXTRA how many are needed)."""
    if not counters[S.NEED_REBUILD]:
        return True
    need_pairs, need_walls = rebuild_neighbour_lists(
        spheres, walls, pairs, wall_contacts, counters, params
    )
    if need_pairs or need_walls:
        counters[S.STATUS] = S.PAIR_CAPACITY if need_pairs else S.WALL_CAPACITY
        counters[S.STATUS_EXTRA] = max(need_pairs, need_walls)
        return False
    counters[S.NEED_REBUILD] = 0
    counters[S.REBUILDS] += 1
    accumulators[S.RADIUS_GROWTH] = 0.0
    return True


@njit(cache=True, error_model="numpy")
def flag_pair_overlap(spheres, pairs, counters, bad):
    """The status of a step stopped by pair ``bad``'s excessive overlap: its two bodies."""
    counters[S.STATUS] = S.EXCESSIVE_OVERLAP
    counters[S.STATUS_INDEX] = spheres.body[pairs.first[bad]]
    counters[S.STATUS_EXTRA] = spheres.body[pairs.second[bad]]
    counters[S.STATUS_STEP] = counters[S.STEP]


@njit(cache=True, error_model="numpy")
def flag_wall_overlap(spheres, wall_contacts, counters, bad):
    """The status of a step stopped by wall contact ``bad``: its body, and -1 - the wall."""
    counters[S.STATUS] = S.EXCESSIVE_OVERLAP
    counters[S.STATUS_INDEX] = spheres.body[wall_contacts.sphere[bad]]
    counters[S.STATUS_EXTRA] = -1 - wall_contacts.wall[bad]
    counters[S.STATUS_STEP] = counters[S.STEP]


@njit(cache=True, error_model="numpy")
def end_step(walls, params, counters, accumulators, largest_sq, status, body):
    """The walls moved and the step counted; a rebuild asked for once the spheres (largest
    squared displacement since the rebuild), the walls or the growth used up the half skin.
    False when a body failed a guard (the status names it)."""
    wall_travel = move_walls(walls, params.dt)
    counters[S.STEP] += 1
    accumulators[S.TIME] += params.dt
    if status != S.OK:
        counters[S.STATUS] = status
        counters[S.STATUS_INDEX] = body
        counters[S.STATUS_STEP] = counters[S.STEP]
        return False
    if math.sqrt(largest_sq) + wall_travel + accumulators[S.RADIUS_GROWTH] > 0.5 * params.skin:
        counters[S.NEED_REBUILD] = 1
    return True


@njit(cache=True, error_model="numpy")
def _move_bodies(bodies, spheres, pairs, wall_contacts, params, accumulators):
    """The body pass of one step: (largest squared displacement since the rebuild, status,
    first failing body)."""
    if params.single_spheres:
        return move_single_spheres(bodies, spheres, pairs, wall_contacts, params, accumulators)
    if params.chunks > 1:
        return move_clumps_in_parallel(bodies, spheres, pairs, wall_contacts, params, accumulators)
    sum_body_forces(bodies, spheres, pairs, wall_contacts, params.gravity)
    translate_bodies(
        bodies, params.dt, params.local_damping, params.gravity, params.damp_gravity, accumulators
    )
    rotate_bodies(
        bodies, params.dt, params.local_damping, accumulators, params.track_sphere_orientation
    )
    largest_sq = place_member_spheres(bodies, spheres)
    status, body = first_failing_body(bodies, params.domain_lo, params.domain_hi)
    return largest_sq, status, body


@njit(cache=True, error_model="numpy")
def step_loop(
    bodies, spheres, walls, pairs, wall_contacts, params, counters, accumulators, n_steps
):
    """The steps of ``advance``, the member spheres already placed (as every step leaves
    them): kernels that run steps between their own updates of the walls call this."""
    for done in range(n_steps):
        if not rebuild_if_asked(
            spheres, walls, pairs, wall_contacts, params, counters, accumulators
        ):
            return done
        bad = sphere_sphere_forces(
            bodies, spheres, pairs, counters[S.N_PAIRS], params, accumulators
        )
        if bad >= 0:
            flag_pair_overlap(spheres, pairs, counters, bad)
            return done
        bad = sphere_wall_forces(
            bodies, spheres, walls, wall_contacts, counters[S.N_WALL_PAIRS], params, accumulators
        )
        if bad >= 0:
            flag_wall_overlap(spheres, wall_contacts, counters, bad)
            return done
        largest_sq, status, body = _move_bodies(
            bodies, spheres, pairs, wall_contacts, params, accumulators
        )
        if not end_step(walls, params, counters, accumulators, largest_sq, status, body):
            return done + 1
    return n_steps


@njit(cache=True, error_model="numpy")
def strain_energy(spheres, walls, pairs, n_pairs, wall_contacts, n_wall_contacts):
    """Energy in the contact springs at the current positions: kn delta^2/2 + |Fs|^2/(2 ks),
    with each contact's combined kn and ks (set at the last neighbour rebuild)."""
    energy = 0.0
    x = spheres.position
    for p in range(n_pairs):
        i, j = pairs.first[p], pairs.second[p]
        distance = math.sqrt(((x[i] - x[j]) ** 2).sum())
        overlap = spheres.radius[i] + spheres.radius[j] - distance
        fs = pairs.shear_force[p]
        if overlap > 0.0:
            energy += 0.5 * pairs.normal_stiffness[p] * overlap * overlap
        if pairs.normal_force[p] != 0.0:
            energy += (fs[0] ** 2 + fs[1] ** 2 + fs[2] ** 2) / (2.0 * pairs.shear_stiffness[p])
    c, u, v, normal = walls.centre, walls.axis_u, walls.axis_v, walls.normal
    for k in range(n_wall_contacts):
        s, w = wall_contacts.sphere[k], wall_contacts.wall[k]
        _, distance, _, _, _ = wall_contact_geometry(
            c, u, v, normal, walls.half_u, walls.half_v, w, x[s, 0], x[s, 1], x[s, 2]
        )
        overlap = spheres.radius[s] - distance
        if distance > 0.0 and overlap > 0.0:  # as sphere_wall_forces decides contact
            energy += 0.5 * wall_contacts.normal_stiffness[k] * overlap * overlap
        if wall_contacts.normal_force[k] != 0.0:
            fs = wall_contacts.shear_force[k]
            energy += (fs[0] ** 2 + fs[1] ** 2 + fs[2] ** 2) / (
                2.0 * wall_contacts.shear_stiffness[k]
            )
    return energy


@njit(cache=True, error_model="numpy")
def rotational_kinetic_energy(bodies):
    energy = 0.0
    for b in range(bodies.mass.shape[0]):
        w = bodies.angular_velocity[b]
        L = bodies.angular_momentum[b]
        energy += 0.5 * (w[0] * L[0] + w[1] * L[1] + w[2] * L[2])
    return energy


_STATUS_TEXT = {
    S.NOT_FINITE: "position, velocity or angular momentum is not finite (NaN/inf): the time step "
    "is probably unstable",
    S.LEFT_DOMAIN: "the body left the simulation domain",
}


def _thread_count(threads):
    """The numba threads of a Simulation: ``threads``, at most the threads numba started
    (NUMBA_NUM_THREADS, by default the machine's cores)."""
    if isinstance(threads, bool) or int(threads) != threads or threads < 1:
        raise ValueError(f"threads must be an integer >= 1, got {threads!r}")
    return min(int(threads), numba.config.NUMBA_NUM_THREADS)


class Simulation:
    """A scene of clumps and walls advanced in time by the numba step loop.

    Parameters: ``dt`` in s (None: automatic, ``time_step_safety`` (0.5) x the critical step),
    ``gravity`` m/s^2, ``local_damping`` alpha (PFC default 0.7), ``damp_gravity`` whether
    a body in free flight is damped too (PFC: yes; deposition: no), ``viscous_damping`` the
    critical ratio of the normal dashpot (0: off), ``skin`` m (None: 0.1 x mean radius),
    ``max_overlap_ratio`` the guard on overlap / smaller radius, ``track_sphere_orientation``
    whether single spheres' quaternions are advanced (PFC's orientation tracking, off by
    default: a sphere's orientation enters no force; clumps are always tracked), ``threads``
    the threads of the pair loop, the gather and the body passes (at most
    NUMBA_NUM_THREADS; 1 runs the serial kernels; clump scenes step as a team of Python
    threads, dem/team.py). Each contact writes rows of its own and
    each body sums its rows in a fixed order, so any thread count gives the same bits.
    """

    def __init__(
        self,
        scene,
        dt=None,
        gravity=(0.0, 0.0, -9.81),
        local_damping=0.7,
        damp_gravity=True,
        viscous_damping=0.0,
        skin=None,
        time_step_safety=0.5,
        max_overlap_ratio=0.5,
        track_sphere_orientation=False,
        threads=1,
    ):
        self.threads = _thread_count(threads)
        self.bodies, self.spheres, self.walls = scene.build()
        if not 0.0 <= local_damping < 1.0:
            raise ValueError(f"local_damping must be in [0, 1), got {local_damping}")
        if viscous_damping < 0.0:
            raise ValueError(f"viscous_damping must be >= 0, got {viscous_damping}")
        if not 0.0 < time_step_safety < STABILITY_BOUND:
            raise ValueError(
                f"time_step_safety must be in (0, {STABILITY_BOUND:g}), got {time_step_safety}"
            )
        self.critical_dt, self.critical_dt_reason = critical_time_step(
            self.bodies, self.spheres, self.walls
        )
        if dt is None:
            dt = time_step_safety * self.critical_dt
        elif not dt > 0.0:
            raise ValueError(f"dt must be positive, got {dt}")
        elif not dt < STABILITY_BOUND * self.critical_dt:
            bound = STABILITY_BOUND * self.critical_dt
            raise ValueError(
                f"dt = {dt:.3g} s is at or above the stable bound {bound:.3g} s "
                f"({STABILITY_BOUND:g} x the critical step, {self.critical_dt_reason}); "
                f"use dt < {bound:.3g} s or dt=None"
            )
        if skin is None:
            skin = 0.1 * float(self.spheres.radius.mean())
        if not skin > 0.0:
            raise ValueError(f"skin must be positive, got {skin}")
        self.params = S.Params(
            dt=float(dt),
            gravity=np.asarray(gravity, dtype=np.float64),
            local_damping=float(local_damping),
            damp_gravity=bool(damp_gravity),
            viscous_damping=float(viscous_damping),
            skin=float(skin),
            max_overlap_ratio=float(max_overlap_ratio),
            domain_lo=np.asarray(scene.domain_lo, dtype=np.float64),
            domain_hi=np.asarray(scene.domain_hi, dtype=np.float64),
            single_spheres=self._only_single_spheres(),
            track_sphere_orientation=bool(track_sphere_orientation),
            chunks=self.threads,
        )
        m = self.spheres.radius.shape[0]
        self.pairs = S.empty_pair_contacts(m, 8 * m + 64)
        self.wall_contacts = S.empty_wall_contacts(m, m + 64)
        self.counters = np.zeros(S.N_COUNTERS, np.int64)
        self.accumulators = np.zeros(S.N_ACCUMULATORS)
        place_member_spheres(self.bodies, self.spheres)
        self._rebuild_now()  # so that the initial strain energy counts initial overlaps
        self.reset_energy()
        self._load_step_loop()

    def _load_step_loop(self):
        """Call ``advance`` for no step, so that every process loads the step loop's compiled
        code before any other kernel that calls it. A kernel that numba compiles in a process
        that loaded its callees from the on-disk cache refers to them by name, and a later
        process that loads that kernel from the cache finds them only if their code is
        loaded there too: otherwise the call goes nowhere and the process dies (SIGSEGV).
        With every process loading the same kernels first, in the same order (the time
        step's, the placement, the neighbour lists, then this), the names always resolve
        (tests/dem/test_kernel_cache.py). No state changes: the members are placed where
        they are."""
        advance(*self._arrays(), 0)

    def _only_single_spheres(self):
        """Every body is one sphere at its centroid: the step may use move_single_spheres."""
        return bool(
            np.all(np.diff(self.bodies.first_sphere) == 1) and not np.any(self.spheres.offset)
        )

    # --- running -----------------------------------------------------------------------
    def _grow(self, status):
        need = int(self.counters[S.STATUS_EXTRA])
        m = self.spheres.radius.shape[0]
        if status == S.PAIR_CAPACITY:
            self.pairs = S.grow_pair_contacts(self.pairs, m, 2 * need, self.counters[S.N_PAIRS])
        else:
            self.wall_contacts = S.grow_wall_contacts(
                self.wall_contacts, m, 2 * need, self.counters[S.N_WALL_PAIRS]
            )

    def _rebuild_now(self):
        while True:
            need_pairs, need_walls = rebuild_neighbour_lists(
                self.spheres, self.walls, self.pairs, self.wall_contacts, self.counters, self.params
            )
            if not (need_pairs or need_walls):
                break
            self.counters[S.STATUS_EXTRA] = max(need_pairs, need_walls)
            self._grow(S.PAIR_CAPACITY if need_pairs else S.WALL_CAPACITY)
        self.counters[S.NEED_REBUILD] = 0
        self.accumulators[S.RADIUS_GROWTH] = 0.0

    def run(self, n_steps):
        """Advance n_steps steps; raises SimulationError when a guard trips."""
        with self._numba_threads():
            return self._run(n_steps)

    @contextlib.contextmanager
    def _numba_threads(self):
        """numba runs this simulation's thread count inside the block (one: untouched)."""
        if self.threads == 1:
            yield
            return
        previous = numba.get_num_threads()
        numba.set_num_threads(self.threads)
        try:
            yield
        finally:
            numba.set_num_threads(previous)

    def _arrays(self):
        """The state every step kernel takes, in its argument order."""
        return (
            self.bodies,
            self.spheres,
            self.walls,
            self.pairs,
            self.wall_contacts,
            self.params,
            self.counters,
            self.accumulators,
        )

    def _run(self, n_steps):
        remaining = int(n_steps)
        while remaining > 0:
            remaining -= self._advance(remaining)
            self._clear_status()

    def _stepped_by_team(self, n_steps=TEAM_MIN_STEPS):
        """Clump scenes on several threads step as a team (dem/team.py) in calls of at least
        TEAM_MIN_STEPS steps; shorter calls, and single spheres, take the fork-and-join
        kernels (the same bits)."""
        return (
            self.params.chunks > 1 and not self.params.single_spheres and n_steps >= TEAM_MIN_STEPS
        )

    def _advance(self, n_steps):
        if self._stepped_by_team(n_steps):
            from .team import advance_together

            return advance_together(self._arrays(), n_steps)
        return advance(*self._arrays(), n_steps)

    def _servo_intervals(self, servo, state, thresholds, max_intervals):
        from .servo import INTERVAL_STEPS, run_servo_intervals

        if self._stepped_by_team(max_intervals * int(servo[INTERVAL_STEPS])):
            from .team import servo_intervals_together

            return servo_intervals_together(self._arrays(), servo, state, thresholds, max_intervals)
        return run_servo_intervals(*self._arrays(), servo, state, thresholds, max_intervals)

    def _clear_status(self):
        """Grow the contact array the loop ran out of, or raise for a tripped guard."""
        status = self.counters[S.STATUS]
        if status == S.OK:
            return
        self.counters[S.STATUS] = S.OK
        if status in (S.PAIR_CAPACITY, S.WALL_CAPACITY):
            self._grow(status)
        else:
            raise SimulationError(self._describe_failure(status))

    def run_servo(self, servo, state, thresholds, max_intervals):
        """Run up to ``max_intervals`` intervals of a stress-controlled wall inside numba
        (dem/servo.py: ``servo`` its parameters, ``state`` its integral, velocity and error
        sums, updated in place); returns the intervals begun. Stops early, before an
        interval, once the reference wall's travel reaches a threshold or the time the
        servo's stop time."""
        from .servo import STEP_STATUS

        with self._numba_threads():
            begun = 0
            while begun < max_intervals:
                k, left, reason = self._servo_intervals(
                    servo, state, thresholds, max_intervals - begun
                )
                begun += k
                if reason != STEP_STATUS:
                    return begun
                self._clear_status()
                self._run(left)  # the rest of the interval, as Simulation.run would
            return begun

    def _describe_failure(self, status):
        step = int(self.counters[S.STATUS_STEP])
        body = int(self.counters[S.STATUS_INDEX])
        where = f"step {step} (t = {self.time:.6g} s), body {body}"
        if status == S.EXCESSIVE_OVERLAP:
            other = int(self.counters[S.STATUS_EXTRA])
            partner = f"wall {-1 - other}" if other < 0 else f"body {other}"
            return (
                f"{where}: overlap with {partner} exceeds {self.params.max_overlap_ratio:g} of "
                "the smaller radius (particles interpenetrate: time step too large, loading too "
                "fast, or walls moving through particles)"
            )
        return f"{where}: {_STATUS_TEXT[status]}"

    # --- state queries -----------------------------------------------------------------
    @property
    def time(self):
        return float(self.accumulators[S.TIME])

    @property
    def step(self):
        return int(self.counters[S.STEP])

    @property
    def dt(self):
        return self.params.dt

    @property
    def n_rebuilds(self):
        return int(self.counters[S.REBUILDS])

    def contact_count(self):
        """Active (touching) sphere-sphere and sphere-wall contacts."""
        n_p, n_w = self.counters[S.N_PAIRS], self.counters[S.N_WALL_PAIRS]
        return (
            int(np.count_nonzero(self.pairs.normal_force[:n_p])),
            int(np.count_nonzero(self.wall_contacts.normal_force[:n_w])),
        )

    def set_wall_velocity(self, wall, velocity):
        self.walls.velocity[wall, :] = velocity

    def place_wall(self, wall, centre):
        """Move a wall to a new centre at once (the neighbour lists are rebuilt)."""
        self.walls.centre[wall, :] = centre
        self.counters[S.NEED_REBUILD] = 1

    def set_friction(self, friction):
        """Set the Coulomb coefficient of every particle (e.g. after frictionless deposition)."""
        if not friction >= 0.0:
            raise ValueError(f"friction must be >= 0, got {friction}")
        self.spheres.friction[:] = friction
        self.counters[S.NEED_REBUILD] = 1  # pairs hold their combined friction (neighbours)

    def scale_bodies(self, factor):
        """Scale every body about its centroid by the length factor ``factor`` at constant
        density (radius expansion): member radii and offsets x f, mass x f^3, principal inertia
        x f^5. Velocities and spins are kept (the angular momentum scales with the inertia);
        contact overlaps change with the radii at the next step.

        The neighbour lists stay valid: a radius that grows by dr closes every listed gap by
        at most dr, so the growth since the last rebuild is added to the displacements in the
        skin criterion (the moved member centres are displacements already). Shrinking
        closes no gap."""
        if not factor > 0.0:
            raise ValueError(f"factor must be positive, got {factor}")
        if factor > 1.0 and self.spheres.radius.size:
            self.accumulators[S.RADIUS_GROWTH] += (factor - 1.0) * float(self.spheres.radius.max())
        self.spheres.radius[:] *= factor
        self.spheres.offset[:] *= factor
        self.bodies.mass[:] *= factor**3
        self.bodies.principal_inertia[:] *= factor**5
        self.bodies.angular_momentum[:] *= factor**5

    def sort_bodies_by_cell(self):
        """Renumber the bodies in the order of the neighbour grid's cells of their centroids
        (dem/ordering.py), so that spheres near in space are near in memory; returns the
        order: new body k is the old body order[k]. Contacts keep their history and the
        neighbour lists are rebuilt, so the motion is the same up to rounding. Indices taken
        before (from the Scene, or per-body arrays of the caller) must be permuted too."""
        reach = 2.0 * float(self.spheres.radius.max()) + self.params.skin
        order = cell_order(
            self.bodies.position, self.params.domain_lo, self.params.domain_hi, reach
        )
        renumber_bodies(
            self.bodies,
            self.spheres,
            self.pairs,
            int(self.counters[S.N_PAIRS]),
            self.wall_contacts,
            int(self.counters[S.N_WALL_PAIRS]),
            order,
        )
        self._reference_position = self._reference_position[order]
        self._rebuild_now()
        return order

    def set_gravity(self, gravity):
        """Change gravity; the energy budget restarts (gravity work is m g . displacement)."""
        self.params.gravity[:] = gravity
        self.reset_energy()

    # --- checkpoints -------------------------------------------------------------------
    _STATE_GROUPS = ("bodies", "spheres", "walls", "pairs", "wall_contacts")

    def state_arrays(self):
        """Every array of the dynamic state, as {"group.field": array} (copies)."""
        arrays = {}
        for group in self._STATE_GROUPS:
            record = getattr(self, group)
            for field in record._fields:
                arrays[f"{group}.{field}"] = getattr(record, field).copy()
        arrays["counters"] = self.counters.copy()
        arrays["accumulators"] = self.accumulators.copy()
        arrays["params.gravity"] = self.params.gravity.copy()
        arrays["energy.reference_position"] = self._reference_position.copy()
        arrays["energy.reference"] = np.array(list(self._reference_energy.values()))
        return arrays

    def restore_state(self, arrays):
        """Continue from ``state_arrays()`` output; the scene must be the same."""
        for group in self._STATE_GROUPS:
            record = getattr(self, group)
            values = {f: np.array(arrays[f"{group}.{f}"]) for f in record._fields}
            for f in ("mass", "radius", "first_sphere", "body"):
                if f in values and values[f].shape != getattr(record, f).shape:
                    raise ValueError(f"checkpoint does not match the scene ({group}.{f} differs)")
            if group == "pairs":  # the force loop's column-major layout, whatever was saved
                setattr(self, group, S.pair_contacts_from(values))
            else:
                setattr(self, group, type(record)(**values))
        self.counters[:] = arrays["counters"]
        self.accumulators[:] = arrays["accumulators"]
        self.params.gravity[:] = arrays["params.gravity"]
        self._reference_position = np.array(arrays["energy.reference_position"])
        self._reference_energy = dict(
            zip(
                self._reference_energy, np.asarray(arrays["energy.reference"]).tolist(), strict=True
            )
        )

    # --- energy --------------------------------------------------------------------------
    def reset_energy(self):
        """Start the energy budget from the present state (references for work and storage)."""
        self.accumulators[: S.TIME] = 0.0
        self.walls.work[:] = 0.0
        self._reference_position = self.bodies.position.copy()
        self._reference_energy = self._stored_energy()

    def _stored_energy(self):
        n_p, n_w = self.counters[S.N_PAIRS], self.counters[S.N_WALL_PAIRS]
        translational = 0.5 * float(np.sum(self.bodies.mass[:, None] * self.bodies.velocity**2))
        return {
            "kinetic_translational": translational,
            "kinetic_rotational": float(rotational_kinetic_energy(self.bodies)),
            "strain": float(
                strain_energy(self.spheres, self.walls, self.pairs, n_p, self.wall_contacts, n_w)
            ),
        }

    def energy(self):
        """Energy terms in J since the last reset_energy, and the balance error.

        stored (kinetic + strain) + dissipated (friction + damping) - initial stored
        = work of gravity + work of the walls; ``balance_error`` is the difference and
        ``relative_balance_error`` that over the largest term of the budget.
        """
        terms = self._stored_energy()
        terms["friction_dissipation"] = float(self.accumulators[S.FRICTION_DISSIPATION])
        terms["local_damping_dissipation"] = float(self.accumulators[S.LOCAL_DAMPING_DISSIPATION])
        terms["viscous_damping_dissipation"] = float(self.accumulators[S.VISCOUS_DISSIPATION])
        displacement = self.bodies.position - self._reference_position
        terms["gravity_work"] = float(
            np.sum(self.bodies.mass[:, None] * displacement * self.params.gravity)
        )
        for w in range(self.walls.work.shape[0]):
            terms[f"wall_work_{w}"] = float(self.walls.work[w])
        wall_work = float(self.walls.work.sum())
        stored = terms["kinetic_translational"] + terms["kinetic_rotational"] + terms["strain"]
        dissipated = (
            terms["friction_dissipation"]
            + terms["local_damping_dissipation"]
            + terms["viscous_damping_dissipation"]
        )
        initial = sum(self._reference_energy.values())
        supplied = initial + terms["gravity_work"] + wall_work
        terms["boundary_work"] = wall_work
        terms["balance_error"] = stored + dissipated - supplied
        scale = max(abs(supplied), stored + dissipated, 1e-300)
        terms["relative_balance_error"] = terms["balance_error"] / scale
        return terms
