"""A team of threads that steps a clump scene together, for a whole call into numba.

The fork-and-join kernels (``parallel=True``) enter and leave two parallel regions every
step, the pair loop and the body pass, and on a 2-vCPU host each region costs several
microseconds of a step of about 90 (docs/benchmarks.md). Here ``params.chunks`` threads
start once per call and meet at spin barriers between the stages of every step instead:

1. thread 0 alone: the servo update at the start of an interval, the rebuild if asked;
2. every thread its chunk of the pair loop, and thread 0 also the wall loop (it touches
   other arrays than the pairs, so the two run at once);
3. every thread its chunk of the clump pass (gather, translation, rotation, placement);
4. thread 0 alone: the energies summed in the serial order, the guards, the walls moved,
   the step counted.

Each thread runs the same compiled range kernels on the same chunks as the fork-and-join
path, the energies add in the same order, so the bits are those of one thread
(tests/dem/test_threads.py). The threads are Python threads running a ``nogil`` kernel:
they do not depend on numba's threading layer, whose scheduler may run two iterations of
a parallel loop on one thread (a spin barrier would then wait forever). A waiting thread
spins, then yields its core to the scheduler, so an oversubscribed machine slows down
instead of stalling.

Starting and ending a team costs about 0.2 ms a call on a 2-vCPU host, so Simulation gives
it only calls of at least engine.TEAM_MIN_STEPS steps (docs/benchmarks.md).
"""

import concurrent.futures
import threading

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from . import state as S
from .contact import _pair_force_loop, finish_pair_forces, pair_loop_arrays, sphere_wall_forces
from .engine import (
    end_step,
    flag_pair_overlap,
    flag_wall_overlap,
    place_members_before_steps,
    rebuild_if_asked,
)
from .integrate import _clump_range, clump_pass_arrays, finish_clump_pass
from .reductions import chunk_start
from .servo import (
    INTERVAL_STEPS,
    MIN_CONTACTS,
    N_PARAMETERS,
    N_STATE,
    RAN_ALL,
    REACHED_THRESHOLD,
    STEP_STATUS,
    WALL,
    floor_stiffness,
    servo_update,
)

# words of the barrier array, each on its own 128-byte line
COUNT, SENSE, STOP, ABORT = 0, 16, 32, 48
N_SYNC = 64
# per-thread words (a line each): the pair loop's excessive overlaps, the bodies failing a
# guard, the wall loop's first excessive contact (thread 0); and the largest displacement
EXCESSIVE, FAILING, WALL_BAD, PER_THREAD = 0, 1, 2, 16
# spins before a waiting thread starts yielding its core
SPINS_BEFORE_YIELD = 1 << 14


def _element_pointer(context, builder, signature, args):
    """The address of array[index], for an intrinsic whose first two arguments they are."""
    ary = context.make_array(signature.args[0])(context, builder, args[0])
    return cgutils.get_item_pointer(context, builder, signature.args[0], ary, [args[1]])


@intrinsic
def _atomic_add(typingctx, array, index, value):
    """array[index] += value atomically (sequentially consistent); returns the old value."""
    sig = types.int64(array, types.intp, types.int64)

    def codegen(context, builder, signature, args):
        ptr = _element_pointer(context, builder, signature, args)
        return builder.atomic_rmw("add", ptr, args[2], "seq_cst")

    return sig, codegen


@intrinsic
def _load_acquire(typingctx, array, index):
    """array[index], read with acquire order: later reads see what the writer wrote first."""
    sig = types.int64(array, types.intp)

    def codegen(context, builder, signature, args):
        ptr = _element_pointer(context, builder, signature, args)
        return builder.load_atomic(ptr, "acquire", 8)

    return sig, codegen


@intrinsic
def _store_release(typingctx, array, index, value):
    """array[index] = value with release order: it is seen only after the writes before it."""
    sig = types.void(array, types.intp, types.int64)

    def codegen(context, builder, signature, args):
        ptr = _element_pointer(context, builder, signature, args)
        builder.store_atomic(args[2], ptr, "release", 8)
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def _yield_core(typingctx):
    """sched_yield(2): let the scheduler run another thread on this core."""
    sig = types.int32()

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.IntType(32), [])
        return builder.call(cgutils.get_or_insert_function(builder.module, fnty, "sched_yield"), [])

    return sig, codegen


@njit(cache=True, error_model="numpy", nogil=True)
def barrier(sync, n_threads, sense):
    """Wait until all n_threads threads arrive (a sense-reversing barrier); returns the new
    sense, or -1 when the team was aborted (a thread failed outside the loop)."""
    sense = 1 - sense
    if _atomic_add(sync, COUNT, 1) == n_threads - 1:
        _store_release(sync, COUNT, 0)
        _store_release(sync, SENSE, sense)
        return sense
    spins = 0
    while _load_acquire(sync, SENSE) != sense:
        if _load_acquire(sync, ABORT):
            return -1
        spins += 1
        if spins > SPINS_BEFORE_YIELD:
            _yield_core()
    return sense


@njit(cache=True, error_model="numpy", nogil=True)
def _pair_chunk(n_pairs, n_wall_contacts, n_threads, t):
    """Thread t's pairs: thread 0 also runs the wall loop, so it takes fewer pairs (a wall
    contact costs about what a pair does). Any split gives the same bits."""
    share = max(0, n_pairs - n_wall_contacts)
    if t == 0:
        return 0, share // n_threads
    lo = share // n_threads
    return lo + chunk_start(n_pairs - lo, n_threads - 1, t - 1), lo + chunk_start(
        n_pairs - lo, n_threads - 1, t
    )


@njit(cache=True, error_model="numpy", nogil=True)
def _start_of_step(scene, call, run, floor, result):
    """Thread 0 before a step: a new servo interval when the last one is done, then the
    rebuild. run = [intervals begun, steps done in this interval, steps per interval,
    intervals at most, servo on]. False when the call ends (result = intervals begun,
    steps done in the last one, reason)."""
    _, spheres, walls, pairs, wall_contacts, params, counters, accumulators = scene
    _, servo, state, thresholds = call
    if run[1] == run[2]:
        if run[0] == run[3]:
            result[0], result[1], result[2] = run[0], run[1], RAN_ALL
            return False
        time = accumulators[S.TIME]
        if run[4] and not servo_update(
            spheres, walls, wall_contacts, params, counters, servo, state, thresholds, floor, time
        ):
            result[0], result[1], result[2] = run[0], run[1], REACHED_THRESHOLD
            return False
        run[0] += 1
        run[1] = 0
    if not rebuild_if_asked(spheres, walls, pairs, wall_contacts, params, counters, accumulators):
        result[0], result[1], result[2] = run[0], run[1], STEP_STATUS
        return False
    return True


@njit(cache=True, error_model="numpy", nogil=True)
def _add_contact_energies(scene, team, wall_energy, run):
    """Thread 0 after the loads: the pairs' and then the walls' dissipation added, as the
    serial step adds them, and the overlap guards. False when an overlap stopped the step
    (result set; the step is not counted)."""
    _, spheres, _, pairs, wall_contacts, params, counters, accumulators = scene
    _, per_thread, _, result = team
    excessive = 0
    for q in range(params.chunks):
        excessive += per_thread[q * PER_THREAD + EXCESSIVE]
    bad = finish_pair_forces(spheres, pairs, counters[S.N_PAIRS], params, accumulators, excessive)
    if bad >= 0:
        flag_pair_overlap(spheres, pairs, counters, bad)
        result[0], result[1], result[2] = run[0], run[1], STEP_STATUS
        return False
    accumulators[0] += wall_energy[0]
    accumulators[2] += wall_energy[2]
    bad = per_thread[WALL_BAD]
    if bad >= 0:
        flag_wall_overlap(spheres, wall_contacts, counters, bad)
        result[0], result[1], result[2] = run[0], run[1], STEP_STATUS
        return False
    return True


@njit(cache=True, error_model="numpy", nogil=True)
def _count_step(scene, team, run):
    """Thread 0 after the clump pass: the losses summed, the guards, the walls moved, the
    step counted. False when a body failed a guard (result set)."""
    bodies, _, walls, _, _, params, counters, accumulators = scene
    _, per_thread, largest, result = team
    failing, largest_sq = 0, 0.0
    for q in range(params.chunks):
        failing += per_thread[q * PER_THREAD + FAILING]
        largest_sq = max(largest_sq, largest[q * PER_THREAD])
    status, body = finish_clump_pass(bodies, params, accumulators, failing)
    run[1] += 1
    if not end_step(walls, params, counters, accumulators, largest_sq, status, body):
        result[0], result[1], result[2] = run[0], run[1], STEP_STATUS
        return False
    return True


@njit(cache=True, error_model="numpy", nogil=True)
def _loads(t, scene, team, pair_arrays, wall_energy):
    """Thread t's chunk of the pair loop; thread 0 also runs the wall loop, its energies
    kept apart to be added in the serial order."""
    bodies, spheres, walls, _, wall_contacts, params, counters, _ = scene
    _, per_thread, _, _ = team
    dt, beta, limit = params.dt, params.viscous_damping, params.max_overlap_ratio
    n_walls = counters[S.N_WALL_PAIRS]
    lo, hi = _pair_chunk(counters[S.N_PAIRS], n_walls, params.chunks, t)
    per_thread[t * PER_THREAD + EXCESSIVE] = _pair_force_loop(*pair_arrays, dt, beta, limit, lo, hi)
    if t == 0:
        wall_energy[0], wall_energy[2] = 0.0, 0.0
        per_thread[WALL_BAD] = sphere_wall_forces(
            bodies, spheres, walls, wall_contacts, n_walls, params, wall_energy
        )


@njit(cache=True, error_model="numpy", nogil=True)
def _an_overlap_stops(params, per_thread):
    """Whether any chunk of pairs or the wall loop found an excessive overlap (every thread
    reads the same words, so every thread gets the same answer)."""
    stop = per_thread[WALL_BAD] >= 0
    for q in range(params.chunks):
        stop |= per_thread[q * PER_THREAD + EXCESSIVE] > 0
    return stop


@njit(cache=True, error_model="numpy", nogil=True)
def team_steps(t, scene, call, team):
    """Thread t of params.chunks: steps until thread 0 ends the call. scene = the
    Simulation's arrays (bodies, spheres, walls, pairs, wall contacts, params, counters,
    accumulators); call = (plan, servo, servo state, thresholds), plan = [steps per
    interval, intervals at most, servo on (1) or off (0)]; team = (barrier words,
    per-thread words, largest displacements, result), result = [intervals begun, steps
    done in the last one, reason] (servo.py's reasons)."""
    bodies, spheres, walls, pairs, wall_contacts, params, _, _ = scene
    plan, servo = call[0], call[1]
    sync, per_thread, largest, _ = team
    n_threads = params.chunks
    pair_arrays = pair_loop_arrays(bodies, spheres, pairs)
    clump_arrays, settings = clump_pass_arrays(bodies, spheres, pairs, wall_contacts, params)
    n_bodies = bodies.mass.shape[0]
    body_lo, body_hi = chunk_start(n_bodies, n_threads, t), chunk_start(n_bodies, n_threads, t + 1)
    run = np.array([0, plan[0], plan[0], plan[1], plan[2]], np.int64)
    floor = 0.0
    if plan[2]:
        floor = floor_stiffness(spheres, walls, int(servo[WALL]), servo[MIN_CONTACTS])
    wall_energy = np.zeros(S.N_ACCUMULATORS)
    sense = 0
    while True:
        if t == 0 and not _start_of_step(scene, call, run, floor, team[3]):
            _store_release(sync, STOP, 1)
        sense = barrier(sync, n_threads, sense)
        if sense < 0 or _load_acquire(sync, STOP):
            return
        _loads(t, scene, team, pair_arrays, wall_energy)
        sense = barrier(sync, n_threads, sense)
        if sense < 0:
            return
        if _an_overlap_stops(params, per_thread):
            if t == 0:
                _add_contact_energies(scene, team, wall_energy, run)
            return
        largest[t * PER_THREAD], per_thread[t * PER_THREAD + FAILING] = _clump_range(
            clump_arrays, settings, body_lo, body_hi
        )
        sense = barrier(sync, n_threads, sense)
        if sense < 0:
            return
        if t == 0:
            _add_contact_energies(scene, team, wall_energy, run)
            if not _count_step(scene, team, run):
                _store_release(sync, STOP, 1)


_POOL = {"executor": None, "threads": 0}
_POOL_LOCK = threading.Lock()


def _pool(workers):
    """A process-wide pool of at least ``workers`` threads (started once, then reused)."""
    with _POOL_LOCK:
        if _POOL["threads"] < workers:
            _POOL["executor"] = concurrent.futures.ThreadPoolExecutor(
                workers, thread_name_prefix="rockshear-team"
            )
            _POOL["threads"] = workers
        return _POOL["executor"]


def _member(t, scene, call, team):
    """Thread t > 0 of a team; a failure aborts the others' barriers."""
    try:
        team_steps(t, scene, call, team)
    except BaseException:
        team[0][ABORT] = 1
        raise


def _run_team(scene, call):
    """team_steps on params.chunks threads, this one as thread 0; returns its result."""
    n_threads = scene[5].chunks
    team = (
        np.zeros(N_SYNC, np.int64),
        np.zeros(n_threads * PER_THREAD, np.int64),
        np.zeros(n_threads * PER_THREAD),
        np.zeros(3, np.int64),
    )
    pool = _pool(n_threads - 1)
    others = [pool.submit(_member, t, scene, call, team) for t in range(1, n_threads)]
    try:
        team_steps(0, scene, call, team)
    except BaseException:
        team[0][ABORT] = 1
        raise
    finally:
        for other in others:
            other.result()
    return team[3]


def advance_together(arrays, n_steps):
    """engine.advance on a team: the steps done (fewer when counters[STATUS] != OK)."""
    bodies, spheres, _, _, _, params, counters, accumulators = arrays
    place_members_before_steps(bodies, spheres, params, counters, accumulators)
    plan = np.array([n_steps, 1, 0], np.int64)
    result = _run_team(arrays, (plan, np.zeros(N_PARAMETERS), np.zeros(N_STATE), np.zeros(3)))
    return int(result[1])


def servo_intervals_together(arrays, servo, state, thresholds, max_intervals):
    """servo.run_servo_intervals on a team: (intervals begun, steps of the last interval
    left undone, reason)."""
    steps = int(servo[INTERVAL_STEPS])
    plan = np.array([steps, max_intervals, 1], np.int64)
    result = _run_team(arrays, (plan, servo, state, thresholds))
    begun, done, reason = (int(v) for v in result)
    return begun, (steps - done if reason == STEP_STATUS else 0), reason
