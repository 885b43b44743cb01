"""The team of dem/team.py: its barrier holds every thread until all arrive, and a team
that outgrows its contact arrays mid-run grows them and goes on with one thread's bits.
(The team's bits on packings, chunkings, guards and a shear run: test_threads.py and
tests/protocol/test_shear_in_engine.py.)"""

import threading

import numba
import numpy as np
import pytest
from numba import njit
from scenes import clump_gas
from test_threads import GRAVITY, assert_bit_identical, packed

from rockshear.dem import state as S
from rockshear.dem.engine import Simulation
from rockshear.dem.team import N_SYNC, barrier

needs_two_threads = pytest.mark.skipif(
    numba.config.NUMBA_NUM_THREADS < 2, reason="numba runs on one thread here"
)


@njit(nogil=True)
def laps(t, n_threads, sync, lap_of, n_laps):
    """Each lap: write the lap, meet, count the threads not yet on it, meet again."""
    early = 0
    sense = 0
    for lap in range(n_laps):
        lap_of[16 * t] = lap
        sense = barrier(sync, n_threads, sense)
        for q in range(n_threads):
            early += lap_of[16 * q] != lap
        sense = barrier(sync, n_threads, sense)
    return early


@pytest.mark.parametrize("n_threads", [2, 3, 5])
def test_no_thread_passes_the_barrier_before_every_thread_arrives(n_threads):
    """Five threads on a 2-core machine too: the waiting ones yield their cores."""
    sync = np.zeros(N_SYNC, np.int64)
    lap_of = np.full(16 * n_threads, -1, np.int64)
    early = np.zeros(n_threads, np.int64)

    def member(t):
        early[t] = laps(t, n_threads, sync, lap_of, 3000)

    laps(0, 1, np.zeros(N_SYNC, np.int64), np.zeros(16, np.int64), 1)  # compile first
    threads = [threading.Thread(target=member, args=(t,)) for t in range(n_threads)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=120)
    assert not any(thread.is_alive() for thread in threads), "a barrier never opened"
    assert early.sum() == 0
    assert np.all(lap_of[::16] == 2999)


def emptied_lists(sim):
    """The contact lists dropped to 16 pairs and 16 wall contacts of capacity, so that the
    next step's rebuild outgrows them inside the team."""
    m = sim.spheres.radius.shape[0]
    sim.pairs = S.empty_pair_contacts(m, 16)
    sim.wall_contacts = S.empty_wall_contacts(m, 16)
    sim.counters[S.N_PAIRS] = sim.counters[S.N_WALL_PAIRS] = 0
    sim.counters[S.NEED_REBUILD] = 1


@needs_two_threads
def test_a_team_that_outgrows_its_contact_arrays_grows_them_with_one_threads_bits():
    start = packed(clump_gas(seed=3))
    runs = []
    for threads in (1, 2):
        sim = Simulation(clump_gas(seed=3), threads=threads, gravity=GRAVITY)
        sim.restore_state(start)
        emptied_lists(sim)
        sim.run(300)
        runs.append(sim)
    assert runs[1]._stepped_by_team()
    assert runs[1].pairs.first.shape[0] > 16 and runs[1].wall_contacts.sphere.shape[0] > 16
    assert runs[1].contact_count()[0] > 20
    assert_bit_identical(*runs)
