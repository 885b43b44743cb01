"""Numba's on-disk cache of the engine, kept consistent with the engine's sources and built
by one process at a time.

Numba's cache of a jitted function embeds the functions it calls but is invalidated only by
changes to its own file: a kernel edited in contact.py would be run stale through the step
loop of engine.py. ``drop_stale_cache`` drops the whole package cache whenever any engine
source changes.

A kernel that numba compiles in a process that loaded its callees from the cache refers to
them by name, and a later process that loads it from the cache without having loaded them
jumps to address 0 (SIGSEGV). Two jobs that start together on an empty cache do exactly
that: each loads what the other has saved and compiles the rest. So the cache is built under
a file lock by one process, which compiles every kernel the runs, the specimens and the
bench call (``compile_engine``), with no callee loaded from the cache; the others wait for
it and then only load. The edges that run simulations (runs, bench, the tests) call
``prepare_kernels`` before the first kernel compiles; importing the engine touches nothing
on disk and changes no numba setting.
"""

import contextlib
import hashlib
import math
from pathlib import Path

import numpy as np

from .target import tune_for_host

ENGINE_DIR = Path(__file__).resolve().parent
SOURCES_MARKER = "rockshear-engine-sources.sha1"
BUILT_MARKER = "rockshear-engine-built.sha1"
LOCK = "rockshear-engine.lock"


def prepare_kernels():
    """Before the first kernel compiles: the CPU tuning (``target.tune_for_host``), then,
    under the cache's lock, a cache consistent with the sources and holding every kernel."""
    tune_for_host()
    with _cache_lock():
        digest = drop_stale_cache()
        built = cache_folder() / BUILT_MARKER
        if _read(built) == digest:
            return
        _drop_kernels(cache_folder())  # a build left unfinished by a killed process included
        compile_engine()
        _write(built, digest)


def cache_folder():
    """The folder of the engine's cached kernels: beside the sources, or, with
    ``NUMBA_CACHE_DIR``, the one numba makes there for this directory (its
    ``get_suitable_cache_subpath``: the directory's name and the sha1 of its path)."""
    from numba.core import config

    if config.CACHE_DIR:
        name = f"{ENGINE_DIR.name}_{hashlib.sha1(str(ENGINE_DIR).encode()).hexdigest()}"
        return Path(config.CACHE_DIR) / name
    return ENGINE_DIR / "__pycache__"


def sources_digest():
    """sha1 of every engine source file."""
    digest = hashlib.sha1()
    for path in sorted(ENGINE_DIR.glob("*.py")):
        digest.update(path.read_bytes())
    return digest.hexdigest()


def drop_stale_cache():
    """Delete the cached kernels (``*.nbi, *.nbc`` of ``cache_folder``) and the built marker
    if any engine source changed since the last call; returns the sources' digest, which a
    marker file holds."""
    digest = sources_digest()
    cache = cache_folder()
    marker = cache / SOURCES_MARKER
    if _read(marker) == digest:
        return digest
    try:
        _drop_kernels(cache)
        (cache / BUILT_MARKER).unlink(missing_ok=True)
        cache.mkdir(parents=True, exist_ok=True)
        marker.write_text(digest)
    except OSError:
        pass  # read-only install: numba caches elsewhere, and nothing here is dropped
    return digest


def _drop_kernels(cache):
    """Delete the cached kernels of ``cache`` (none in a read-only folder)."""
    try:
        for stale in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
            stale.unlink(missing_ok=True)
    except OSError:
        pass


@contextlib.contextmanager
def _cache_lock():
    """An exclusive lock on the cache folder, held while it is checked and built (released
    by the system if the holder dies). Without a writable folder there is no lock, and
    numba caches in its user-wide folder, unguarded."""
    try:
        import fcntl

        cache = cache_folder()
        cache.mkdir(parents=True, exist_ok=True)
        handle = open(cache / LOCK, "a")
    except (ImportError, OSError):
        yield
        return
    with handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _read(path):
    try:
        return path.read_text()
    except OSError:
        return None


def _write(path, text):
    try:
        path.write_text(text)
    except OSError:
        pass


def compile_engine():
    """Call every kernel that specimens, shear runs and the bench reach, on small scenes,
    so that this process compiles them all, on an empty cache: clumps in a closed box with the
    neighbour lists, the body ordering, growth and the servo intervals with a drive, on one
    thread and as a team of two when numba has two; single spheres on one thread and on
    two."""
    import numba

    from .engine import TEAM_MIN_STEPS, Simulation

    teams = sorted({1, min(2, numba.config.NUMBA_NUM_THREADS)})
    for threads in teams:
        sim = Simulation(_closed_box(clumps=True), threads=threads)
        sim.sort_bodies_by_cell()
        sim.scale_bodies(1.001)
        sim.set_friction(0.3)
        sim.run(TEAM_MIN_STEPS)
        sim.run(3)
        _servo_intervals(sim, TEAM_MIN_STEPS)
        _servo_intervals(sim, 2)
        sim.energy()
        sim.contact_count()
        spheres = Simulation(_closed_box(clumps=False), threads=threads)
        spheres.run(TEAM_MIN_STEPS)
        spheres.energy()


def _closed_box(clumps, n=3, half=0.05):
    """n^3 bodies (two-sphere clumps, or spheres) on a lattice in a closed box of six walls,
    under gravity, moving."""
    from .clump import ClumpTemplate
    from .scene import Scene

    scene = Scene((-half - 0.01,) * 3, (half + 0.01,) * 3)
    axes = np.eye(3)
    for k in range(3):
        for side in (-1.0, 1.0):
            centre, normal = side * half * axes[k], -side * axes[k]
            scene.add_wall(centre, normal, axes[(k + 1) % 3], half, half, friction=0.3)
    if clumps:
        offsets = np.array([[-0.5, 0.0, 0.0], [0.5, 0.0, 0.0]])
        scene.add_template(ClumpTemplate("pair", offsets, np.ones(2)))
    rng = np.random.default_rng(1)
    sites = (np.arange(n) + 0.5) * (2.0 * half / n) - half
    for x in sites:
        for y in sites:
            for z in sites:
                material = dict(friction=0.5, velocity=rng.normal(0.0, 0.1, 3))
                if clumps:
                    scene.add_clump("pair", (x, y, z), 3e-6, 2650.0, **material)
                else:
                    scene.add_sphere((x, y, z), 0.008, 2650.0, **material)
    return scene


def _servo_intervals(sim, max_intervals):
    """The top wall (index 5, normal -z) servo-held at 1 kPa, the side walls at +x and -x
    driven along x: the servo intervals a consolidation and a shear run take; and the servo
    velocity alone, which the preparation's plate asks for from Python."""
    from . import servo as SV
    from . import state as S

    p = np.zeros(SV.N_PARAMETERS)
    p[SV.WALL], p[SV.TARGET], p[SV.GAIN], p[SV.MAX_VELOCITY] = 5, 1e3, 0.3, 0.01
    p[SV.INTERVAL_STEPS], p[SV.INTEGRAL_TIME], p[SV.LENGTH], p[SV.WIDTH] = 1, 0.01, 0.1, 0.1
    p[SV.REFERENCE_WALL], p[SV.REFERENCE_AXIS], p[SV.MIN_CONTACTS] = 0, 0, 1
    p[SV.INTEGRATE], p[SV.STOP_TIME] = 1, math.inf
    p[SV.DRIVEN_WALLS], p[SV.DRIVE_SPEED], p[SV.DRIVE_RAMP_TIME] = 1 + 2, 1e-3, 1e-4
    sim.run_servo(p, np.zeros(SV.N_STATE), np.full(3, math.inf), max_intervals)
    # wall, area (m^2), stress error (Pa), interval (s), gain, max velocity (m/s), contacts
    plate = (5, 0.01, 1.0, 1e-5, 0.3, 0.01, 1.0)
    n_wall_contacts = sim.counters[S.N_WALL_PAIRS]
    SV.servo_velocity(sim.spheres, sim.walls, sim.wall_contacts, n_wall_contacts, *plate)
