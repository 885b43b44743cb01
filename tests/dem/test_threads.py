"""Threads: the pair loop, the gather and the body passes run in chunks on numba threads.

Each contact writes rows of its own and each body sums its rows in a fixed order, so a run
on any number of threads, split in any number of chunks, must reproduce the serial run bit
for bit: positions, quaternions, angular momenta, contact and wall forces, energies.
"""

import numba
import numpy as np
import pytest
from scenes import RADIUS, RHO, TEMPLATES, VOLUME, add_closed_box, clump_gas

from rockshear.dem.engine import Simulation, SimulationError
from rockshear.dem.scene import Scene

STEPS = 2000

needs_two_threads = pytest.mark.skipif(
    numba.config.NUMBA_NUM_THREADS < 2, reason="numba runs on one thread here"
)


def sphere_gas(seed=5, n=60):
    """Single spheres (the fused body pass) of random sizes in a closed box."""
    rng = np.random.default_rng(seed)
    half = 0.06
    scene = Scene((-half - 0.01,) * 3, (half + 0.01,) * 3)
    add_closed_box(scene, half, friction=0.4)
    lattice = np.linspace(-half + 1.5 * RADIUS, half - 1.5 * RADIUS, 5)
    sites = np.array(np.meshgrid(lattice, lattice, lattice)).reshape(3, -1).T
    for site in sites[rng.permutation(len(sites))[:n]]:
        scene.add_sphere(
            site,
            RADIUS * rng.uniform(0.9, 1.4),
            RHO,
            normal_stiffness=1e7,
            friction=0.5,
            velocity=rng.normal(0.0, 0.5, 3),
            angular_velocity=rng.normal(0.0, 20.0, 3),
        )
    return scene


GRAVITY = (0.0, 0.0, -500.0)  # the clumps pile up on the floor within 10000 steps


def packed(scene, **options):
    """The state of ``scene`` after it has fallen onto the floor under strong gravity."""
    sim = Simulation(scene, gravity=GRAVITY, **options)
    sim.run(10_000)
    return sim.state_arrays()


def run(scene, threads, start=None, chunks=None, **options):
    """STEPS steps on ``threads`` threads from the state ``start`` (default: the scene as
    built), the loops split in ``chunks`` (default: one per thread); also returns the
    largest number of touching pairs seen."""
    sim = Simulation(scene, threads=threads, gravity=GRAVITY, **options)
    if start is not None:
        sim.restore_state(start)
    if chunks is not None:
        sim.params = sim.params._replace(chunks=chunks)
    sim.set_wall_velocity(0, (0.0, 0.0, 0.05))  # a moving wall: wall work too
    most_pairs = 0
    for _ in range(10):
        sim.run(STEPS // 10)
        most_pairs = max(most_pairs, sim.contact_count()[0])
    return sim, most_pairs


def assert_bit_identical(a, b):
    for field in ("position", "velocity", "quaternion", "angular_momentum", "angular_velocity"):
        np.testing.assert_array_equal(getattr(a.bodies, field), getattr(b.bodies, field), field)
    np.testing.assert_array_equal(a.spheres.position, b.spheres.position)
    np.testing.assert_array_equal(a.counters, b.counters)
    n = int(a.counters[0])
    np.testing.assert_array_equal(a.pairs.force[:n], b.pairs.force[:n])
    np.testing.assert_array_equal(a.pairs.shear_force[:n], b.pairs.shear_force[:n])
    np.testing.assert_array_equal(a.walls.force, b.walls.force)
    np.testing.assert_array_equal(a.walls.moment, b.walls.moment)
    np.testing.assert_array_equal(a.accumulators, b.accumulators)
    assert a.energy() == b.energy()


@pytest.fixture(scope="module")
def clump_packing():
    return packed(clump_gas())


@pytest.fixture(scope="module")
def serial_clumps(clump_packing):
    return run(clump_gas(), threads=1, start=clump_packing)


@needs_two_threads
@pytest.mark.slow
def test_a_clump_packing_on_two_threads_is_bit_identical_to_one(clump_packing, serial_clumps):
    serial, most_pairs = serial_clumps
    assert serial.params.chunks == 1  # the serial kernels
    assert most_pairs > 20, "the scene must exercise the pair loop"
    assert serial.contact_count()[1] > 10
    parallel, _ = run(clump_gas(), threads=2, start=clump_packing)
    assert parallel.params.chunks == 2
    assert_bit_identical(serial, parallel)


@needs_two_threads
@pytest.mark.slow
@pytest.mark.parametrize("chunks", [3, 7])
def test_any_split_into_chunks_gives_the_same_bits(clump_packing, serial_clumps, chunks):
    """Uneven chunks, and more chunks than threads, change nothing."""
    serial, _ = serial_clumps
    parallel, _ = run(clump_gas(), threads=2, start=clump_packing, chunks=chunks)
    assert_bit_identical(serial, parallel)


@needs_two_threads
def test_dashpot_and_tracked_sphere_orientation_are_bit_identical_on_two_threads():
    """The viscous work is booked per pair, the orientation of single spheres per body."""
    options = dict(viscous_damping=0.3, track_sphere_orientation=True)
    start = packed(clump_gas(seed=8), **options)
    serial, most_pairs = run(clump_gas(seed=8), threads=1, start=start, **options)
    assert most_pairs > 20
    parallel, _ = run(clump_gas(seed=8), threads=2, start=start, **options)
    assert_bit_identical(serial, parallel)


@needs_two_threads
@pytest.mark.slow
@pytest.mark.parametrize("track", [False, True])
def test_single_spheres_on_two_threads_are_bit_identical_to_one(track):
    serial, most_pairs = run(sphere_gas(), threads=1, track_sphere_orientation=track)
    assert serial.params.single_spheres
    assert most_pairs > 10
    parallel, _ = run(sphere_gas(), threads=2, track_sphere_orientation=track)
    assert_bit_identical(serial, parallel)


def flying_clumps(leaving):
    """Four clumps apart in free space (a 0.1 m domain); those in ``leaving`` fly out of it
    together, at the same step."""
    scene = Scene((-0.05,) * 3, (0.05,) * 3)
    scene.add_template(TEMPLATES[0])
    for b, y in enumerate((-0.03, -0.01, 0.01, 0.03)):
        speed = -20.0 if b in leaving else 0.0
        scene.add_clump(TEMPLATES[0].name, (-0.03, y, 0.0), VOLUME, RHO, velocity=(speed, 0, 0))
    return scene


def failure(scene, threads, chunks=None, poison=None):
    """The SimulationError's message of a run of ``scene``; ``poison`` a body whose
    velocity is set to NaN first."""
    sim = Simulation(scene, threads=threads, gravity=(0.0, 0.0, 0.0))
    if chunks is not None:
        sim.params = sim.params._replace(chunks=chunks)
    if poison is not None:
        sim.bodies.velocity[poison, 1] = np.nan
    with pytest.raises(SimulationError) as error:
        sim.run(10_000)
    return str(error.value)


@needs_two_threads
@pytest.mark.parametrize(
    "leaving, poison, expected",
    [
        ({1, 3}, None, "body 1: the body left"),  # two at once: the first one is named
        ({3}, None, "body 3: the body left"),  # in the last chunk
        (set(), 2, "body 2: position, velocity or angular momentum is not finite"),
    ],
)
def test_the_guards_name_the_same_body_and_step_on_any_chunking(leaving, poison, expected):
    serial = failure(flying_clumps(leaving), threads=1, poison=poison)
    assert expected in serial
    for chunks in (2, 3):
        assert failure(flying_clumps(leaving), threads=2, chunks=chunks, poison=poison) == serial


@needs_two_threads
def test_a_run_leaves_numba_thread_count_as_it_found_it():
    before = numba.get_num_threads()
    sim = Simulation(sphere_gas(n=8), threads=2)
    sim.run(5)
    assert numba.get_num_threads() == before


def test_more_threads_than_numba_has_are_capped():
    sim = Simulation(sphere_gas(n=8), threads=10_000)
    assert sim.threads == numba.config.NUMBA_NUM_THREADS
    assert sim.params.chunks == sim.threads


@pytest.mark.parametrize("threads", [0, -1, 1.5, True])
def test_a_thread_count_below_one_or_not_an_integer_is_refused(threads):
    with pytest.raises(ValueError, match="threads"):
        Simulation(sphere_gas(n=8), threads=threads)
