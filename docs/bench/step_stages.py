"""Where a step's time goes, on 1 and 2 numba threads: each stage of the step loop timed
alone on the bench packing (``rockshear bench``'s cached packing, bodies ordered by cell,
the upper box moving). The whole step on two threads is timed as clump scenes step (a team
of threads, dem/team.py) and with the fork-and-join kernels.

    python docs/bench/step_stages.py --parents 700 --steps 2000 --rounds 8
    python docs/bench/step_stages.py --specimen results/specimens/A/seed1.nc

With ``--specimen`` the stages are timed on a shear run's state instead: the specimen
consolidated at 200 kPa (k = 1e8 N/m) and sheared past the start-up ramp, as a campaign run
is, and more stages are timed: the guards' pass over the bodies and the servo's update
(both serial, every step), and whole steps with the servo inside numba, as the run steps.

Stages: the sphere-sphere pair loop (the serial kernel, the parallel kernel on one chunk and
one thread, and on two chunks and two threads), the sphere-wall loop (serial in every case),
the body pass (gather, translation, rotation, member placement: serial kernels on one thread,
the parallel kernel on two) and the whole step (``Simulation.run``). Each stage runs
``--steps`` times inside one numba loop, from the same state each time; the rounds
alternate the variants, and each figure is the median over the rounds, in us per step.
Rows are appended to docs/bench/step_stages.csv with ``--label``, the git commit, the load
before and the share of CPU time the host stole over the rounds (``host_steal_percent``).
"""

import argparse
import os
import time
from pathlib import Path

import numba
import numpy as np
from numba import njit

from rockshear.dem.cache import prepare_kernels

prepare_kernels()  # the host's tuning, before any kernel is loaded

from rockshear.bench.benchmark import sheared_packing  # noqa: E402
from rockshear.bench.host import cpu_ticks, steal_percent, steal_share  # noqa: E402
from rockshear.bench.records import append_rows  # noqa: E402
from rockshear.dem import state as S  # noqa: E402
from rockshear.dem.contact import (  # noqa: E402
    _pair_force_chunks,
    _pair_force_loop,
    pair_loop_arrays,
    sphere_wall_forces,
)
from rockshear.dem.integrate import (  # noqa: E402
    first_failing_body,
    move_clumps_in_parallel,
    place_member_spheres,
    rotate_bodies,
    sum_body_forces,
    translate_bodies,
)
from rockshear.dem.servo import N_STATE, servo_velocity  # noqa: E402
from rockshear.store.provenance import git_commit  # noqa: E402

CSV = Path(__file__).resolve().parent / "step_stages.csv"


@njit
def serial_pairs(arrays, dt, n, steps):
    for _ in range(steps):
        _pair_force_loop(*arrays, dt, 0.0, 0.5, 0, n)


@njit
def parallel_pairs(arrays, dt, n, chunks, steps):
    for _ in range(steps):
        _pair_force_chunks(*arrays, dt, 0.0, 0.5, n, chunks)


@njit
def wall_loop(bodies, spheres, walls, wall_contacts, n, params, accumulators, steps):
    for _ in range(steps):
        sphere_wall_forces(bodies, spheres, walls, wall_contacts, n, params, accumulators)


@njit
def serial_body_pass(bodies, spheres, pairs, wall_contacts, params, accumulators, steps):
    for _ in range(steps):
        sum_body_forces(bodies, spheres, pairs, wall_contacts, params.gravity)
        translate_bodies(
            bodies,
            params.dt,
            params.local_damping,
            params.gravity,
            params.damp_gravity,
            accumulators,
        )
        rotate_bodies(bodies, params.dt, params.local_damping, accumulators, False)
        place_member_spheres(bodies, spheres)


@njit
def parallel_body_pass(bodies, spheres, pairs, wall_contacts, params, accumulators, steps):
    for _ in range(steps):
        move_clumps_in_parallel(bodies, spheres, pairs, wall_contacts, params, accumulators)


@njit
def guards(bodies, lo, hi, steps):
    for _ in range(steps):
        first_failing_body(bodies, lo, hi)


@njit
def servo_updates(spheres, walls, wall_contacts, n, wall, min_contacts, steps):
    """The servo's velocity for a 0.09 m2 plate, as each update computes it."""
    for _ in range(steps):
        servo_velocity(
            spheres, walls, wall_contacts, n, wall, 0.09, 1.0, 1e-5, 0.5, 1.0, min_contacts
        )


def sheared_run(specimen_path):
    """The simulation of a shear run of the specimen at 200 kPa, k = 1e8, past its ramp,
    and its servo's parameters."""
    from rockshear.pipeline.config import load_config
    from rockshear.protocol.direct_shear import DirectShearTest
    from rockshear.runs import Progress
    from rockshear.store import io

    config = load_config(None)
    config["test"]["max_shear_strain"] = 0.004
    config["test"]["snapshot_strains"] = []
    test = DirectShearTest(io.read_specimen(specimen_path), config, 200e3, 1e8)
    progress = Progress("step_stages")  # silent unless logging shows INFO
    test.consolidate(progress)
    test.shear(progress)
    return test.sim, test._servo_parameters()


def run_stage_calls(sim, servo):
    """The stages only a shear run has: the guards, the servo update, and whole steps with
    the servo inside numba (``Simulation.run_servo``, the run's own loop)."""
    from rockshear.dem.servo import MIN_CONTACTS, WALL

    wall, min_contacts = int(servo[WALL]), servo[MIN_CONTACTS]
    n_walls = int(sim.counters[S.N_WALL_PAIRS])
    lo, hi = sim.params.domain_lo, sim.params.domain_hi
    wall_args = (sim.spheres, sim.walls, sim.wall_contacts, n_walls, wall, min_contacts)
    return {
        "guards (first_failing_body)": (1, lambda k: guards(sim.bodies, lo, hi, k)),
        "servo update": (1, lambda k: servo_updates(*wall_args, k)),
        "servo steps, 1 thread": (1, servo_steps(sim, servo, 1)),
        "servo steps, 2 threads": (2, servo_steps(sim, servo, 2)),
        "servo steps, 2 threads, fork-and-join kernels": (2, servo_steps(sim, servo, 2, False)),
    }


def servo_steps(sim, servo, threads, team=True):
    """k servo intervals of one step each, as a run's shearing takes them."""
    no_threshold = np.ones(3)

    def run(k):
        sim.params = sim.params._replace(chunks=threads)
        sim.threads = threads
        if not team:
            sim._stepped_by_team = lambda *_: False
        try:
            sim.run_servo(servo, np.zeros(N_STATE), no_threshold, k)
        finally:
            sim.__dict__.pop("_stepped_by_team", None)

    return run


def stage_calls(sim, steps):
    """Each variant: (threads, a call that runs the stage ``steps`` times)."""
    one = sim.params._replace(chunks=1)
    two = sim.params._replace(chunks=2)
    n_pairs, n_walls = int(sim.counters[S.N_PAIRS]), int(sim.counters[S.N_WALL_PAIRS])
    arrays = pair_loop_arrays(sim.bodies, sim.spheres, sim.pairs)
    body_args = (sim.bodies, sim.spheres, sim.pairs, sim.wall_contacts)
    wall_args = (sim.bodies, sim.spheres, sim.walls, sim.wall_contacts, n_walls)

    def whole_step(params, team=True):
        def run(k):
            sim.params = params
            sim.threads = params.chunks
            if not team:  # the fork-and-join kernels, as clump scenes stepped before dem/team.py
                sim._stepped_by_team = lambda *_: False
            try:
                sim.run(k)
            finally:
                sim.__dict__.pop("_stepped_by_team", None)

        return run

    return {
        "pairs, serial kernel": (1, lambda k: serial_pairs(arrays, one.dt, n_pairs, k)),
        "pairs, parallel kernel, 1 chunk": (
            1,
            lambda k: parallel_pairs(arrays, one.dt, n_pairs, 1, k),
        ),
        "pairs, parallel kernel, 2 chunks": (
            2,
            lambda k: parallel_pairs(arrays, one.dt, n_pairs, 2, k),
        ),
        "walls": (1, lambda k: wall_loop(*wall_args, one, sim.accumulators, k)),
        "body pass, serial": (1, lambda k: serial_body_pass(*body_args, one, sim.accumulators, k)),
        "body pass, parallel": (
            2,
            lambda k: parallel_body_pass(*body_args, two, sim.accumulators, k),
        ),
        "step, 1 thread": (1, whole_step(one)),
        "step, 2 threads": (2, whole_step(two)),
        "step, 2 threads, fork-and-join kernels": (2, whole_step(two, team=False)),
    }


def time_stages(sim, steps, rounds, extra=None):
    start = sim.state_arrays()
    calls = stage_calls(sim, steps) | (extra or {})
    times = {name: [] for name in calls}
    for threads, call in calls.values():  # compile or load every variant first
        numba.set_num_threads(threads)
        call(2)
    for _ in range(rounds):
        for name, (threads, call) in calls.items():
            numba.set_num_threads(threads)
            sim.restore_state(start)
            t0 = time.perf_counter()
            call(steps)
            times[name].append((time.perf_counter() - t0) / steps * 1e6)
    return times


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--parents", type=int, default=700)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--rounds", type=int, default=8)
    parser.add_argument("--specimen", type=Path, help="time a shear run's state of this specimen")
    parser.add_argument("--label", default="", help="what is compared (written to the CSV)")
    args = parser.parse_args()
    load = os.getloadavg()[0]
    if args.specimen:
        sim, servo = sheared_run(args.specimen)
        extra = run_stage_calls(sim, servo)
        size = "/".join(args.specimen.with_suffix("").parts[-2:])  # e.g. A/seed1
    else:
        sim, extra = sheared_packing("clumps", lambda *a: None, args.parents, 2, "cell"), None
        size = args.parents
    ticks = cpu_ticks()
    times = time_stages(sim, args.steps, args.rounds, extra)
    stolen = steal_share(ticks, cpu_ticks())
    rows = []
    for name, values in times.items():
        row = {
            "label": args.label,
            "git_commit": git_commit()[:7],
            "parents": size,
            "spheres": int(sim.spheres.radius.shape[0]),
            "pairs": int(sim.counters[S.N_PAIRS]),
            "stage": name,
            "rounds": args.rounds,
            "median_us": round(float(np.median(values)), 1),
            "min_us": round(float(np.min(values)), 1),
            "max_us": round(float(np.max(values)), 1),
            "load_before": round(load, 2),
            "host_steal_percent": steal_percent(stolen),
        }
        rows.append(row)
        print(f"{name:34s} {row['median_us']:7.1f} us  ({row['min_us']}-{row['max_us']})")
    append_rows(CSV, list(rows[0]), rows)


if __name__ == "__main__":
    main()
