"""`rockshear bench`: engine throughput on a dense gradation-A-like packing in the shear box.

The packing (about 700 clumps of 4 templates, or as many single spheres, parent diameters
0.025-0.035 m, seed fixed) is built once and cached; building it is not timed. The timed
part runs a fixed number of steps with the upper box and top plate moving in +y at
0.05 m/s (kn = 1e8 N/m, walls 1e9 N/m, friction 0.6), after one untimed step so that JIT
compilation is excluded. ``--parents N`` sets the particle count; the box's footprint grows
as sqrt(N / 700) (bench_box), so the packing keeps its height at any N. ``--threads`` runs
the engine on that many numba threads (the same bits); the report gives the process's peak
resident memory and the share of CPU time the host stole during the timed steps (on a
virtual machine; rockshear.bench.host).
"""

import hashlib
import json
import logging
import math
import os
import resource
import time
from pathlib import Path

import numpy as np

from .. import __version__
from ..dem.cache import prepare_kernels
from ..dem.clump import ClumpTemplate
from ..dem.engine import Simulation
from ..dem.scene import Scene
from ..protocol.packing import place_clumps_in_column
from ..protocol.shear_box import MOVING_WITH_UPPER_BOX, ShearBox
from ..protocol.templates import default_templates
from ..store.provenance import packing_version
from .host import cpu_ticks, steal_share, steal_text

logger = logging.getLogger(__name__)

SHEAR_VELOCITY = 0.05  # m/s
PARTICLE_STIFFNESS = 1e8  # N/m
WALL_STIFFNESS = 1e9  # N/m
FRICTION = 0.6
SOLID_DENSITY = 2650.0  # kg/m^3
N_PARENTS = 700
SEED = 20140601


def _cache_dir():
    root = os.environ.get("XDG_CACHE_HOME", os.path.join(os.path.expanduser("~"), ".cache"))
    return Path(root) / "rockshear" / "bench"


def bench_box(n_parents=N_PARENTS):
    """The bench's shear box for ``n_parents`` particles: the 0.30 x 0.30 m footprint of 700
    grows as sqrt(N / 700) (never below it), so the loose column keeps about the height it has
    at 700 and the compacted packing its 0.20 m, at any N. The walls reach 0.7 m up to 7000
    particles (the packings measured so far) and 0.8 m beyond: the column of 30 000 clumps
    reaches 0.703 m."""
    scale = math.sqrt(max(1.0, n_parents / N_PARENTS))
    base = ShearBox()
    walls = 0.7 if n_parents <= 7000 else 0.8
    return ShearBox(length=base.length * scale, width=base.width * scale, wall_height=walls)


def build_scene(particles="clumps", n_parents=N_PARENTS, seed=SEED):
    """The bench scene before deposition: (scene, box, wall indices)."""
    if particles not in ("clumps", "spheres"):
        raise ValueError(f"--particles must be 'clumps' or 'spheres', got {particles!r}")
    rng = np.random.default_rng(seed)
    box = bench_box(n_parents)
    scene = Scene(*box.domain())
    templates = default_templates()
    for t in templates:
        scene.add_template(t)
    diameters = np.clip(rng.normal(0.03, 0.0025, n_parents), 0.025, 0.035)
    material = dict(normal_stiffness=PARTICLE_STIFFNESS, friction=0.0)
    if particles == "spheres":
        # a one-member template: a clump equal to its parent sphere
        templates = [ClumpTemplate("sphere", np.zeros((1, 3)), np.array([0.5]))]
        scene.add_template(templates[0])
    _, top = place_clumps_in_column(
        scene, box, diameters, templates, rng, SOLID_DENSITY, **material
    )
    walls = box.add_walls(scene, top + 0.005, normal_stiffness=WALL_STIFFNESS, friction=0.0)
    return scene, box, walls


def dense_packing(particles="clumps", progress=print, n_parents=N_PARENTS, threads=1):
    """A Simulation holding the dense packing, from the cache when possible (the packing
    is the same for any thread count)."""
    scene, box, walls = build_scene(particles, n_parents)
    sim = Simulation(scene, damp_gravity=False, threads=threads)
    # the key changes with the version, the code that builds the packing and the layout of
    # the state arrays
    layout = ",".join(sorted(sim.state_arrays()))
    recipe = f"{__version__}-{packing_version()}-{particles}-{n_parents}-{SEED}-{layout}"
    key = hashlib.sha1(recipe.encode()).hexdigest()[:12]
    path = _cache_dir() / f"packing-{particles}-{n_parents}-{key}.npz"
    if path.exists():
        with np.load(path) as data:
            sim.restore_state(dict(data))
        return sim, box, walls
    progress(f"building the bench packing ({particles}, once; cached in {path}) ...")
    deposit_and_compact(sim, box, walls, progress)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez(tmp, **sim.state_arrays())
    os.replace(tmp, path)
    _remove_stale_packings(path, particles, n_parents)
    return sim, box, walls


def _remove_stale_packings(path, particles, n_parents):
    """Packings of the same kind and size built by other engine versions are never read
    again (the key changes with the engine): remove them, and those of the name without the
    size (``packing-<kind>-<engine>.npz``), instead of letting the cache grow by 3 MB per
    version."""
    folder = path.parent
    stale = [*folder.glob(f"packing-{particles}-{n_parents}-*.npz")]
    stale += folder.glob(f"packing-{particles}-{'[0-9a-f]' * 12}.npz")
    for old in stale:
        if old != path:
            old.unlink(missing_ok=True)


def deposit_and_compact(sim, box, walls, progress):
    """Frictionless fall under strong gravity, then the top plate pushes down to H = 0.20 m."""
    top = walls["top_plate"]
    sim.set_gravity((0.0, 0.0, -4 * 9.81))  # a faster fall: the bench only needs a dense packing
    sim.run(int(0.15 / sim.dt))
    surface = float((sim.spheres.position[:, 2] + sim.spheres.radius).max())
    sim.place_wall(top, (box.length / 2, box.width / 2, surface + 0.001))
    sim.set_wall_velocity(top, (0.0, 0.0, -1.0))
    while sim.walls.centre[top, 2] > box.height:
        sim.run(200)
    sim.set_wall_velocity(top, (0.0, 0.0, 0.0))
    sim.set_gravity((0.0, 0.0, -9.81))
    sim.set_friction(FRICTION)
    sim.run(5000)  # settle with friction before timing
    progress(f"packing ready at t = {sim.time:.3f} s, {sim.step} steps")


ORDERS = ("cell", "placement")


def sheared_packing(particles, progress, n_parents, threads, order):
    """The cached dense packing in the given body order, its upper box moving at the bench's
    shear velocity, stepped once so that the kernels are compiled (or loaded) before any
    timing."""
    sim, _, walls = dense_packing(particles, progress, n_parents, threads)
    if order == "cell":
        sim.sort_bodies_by_cell()
    for name in MOVING_WITH_UPPER_BOX:
        sim.set_wall_velocity(walls[name], (0.0, SHEAR_VELOCITY, 0.0))
    sim.run(1)
    return sim


def run_benchmark(
    particles="clumps",
    steps=20000,
    progress=print,
    n_parents=N_PARENTS,
    repeat=1,
    threads=1,
    order="cell",
):
    """Time ``steps`` steps ``repeat`` times, each from the same state (so each repetition
    does exactly the same work) and report the median repetition: on a shared machine the
    median of several is the figure, a single run may land in a burst of other load.

    ``max_rss_mb`` is the process's peak resident memory (getrusage), building or loading
    the packing included: what a run of this size needs.

    ``order``: "cell" renumbers the bodies by cell before timing, as a specimen is; with
    "placement" they stay in the order they were placed (random in space), for comparison.
    Both time the same packing."""
    if order not in ORDERS:
        raise ValueError(f"--order must be one of {list(ORDERS)}, got {order!r}")
    prepare_kernels()
    sim = sheared_packing(particles, progress, n_parents, threads, order)
    start_state = sim.state_arrays()
    rebuilds = sim.n_rebuilds
    times = []
    ticks_before = cpu_ticks()
    for _ in range(repeat):
        sim.restore_state(start_state)
        start = time.perf_counter()
        sim.run(steps)
        times.append(time.perf_counter() - start)
    stolen = steal_share(ticks_before, cpu_ticks())
    wall_s = float(np.median(times))
    n_spheres = int(sim.spheres.radius.shape[0])
    n_bodies = int(sim.bodies.mass.shape[0])
    pair_contacts, wall_contacts = sim.contact_count()
    return {
        "particles": particles,
        "bodies": n_bodies,
        "spheres": n_spheres,
        "steps": int(steps),
        "dt": sim.dt,
        "repeats": int(repeat),
        "wall_s": wall_s,
        "wall_s_all": times,
        "steps_per_s": steps / wall_s,
        "sphere_steps_per_s": steps * n_spheres / wall_s,
        "body_steps_per_s": steps * n_bodies / wall_s,
        "contacts": pair_contacts + wall_contacts,
        "contacts_per_sphere": 2.0 * pair_contacts / n_spheres + wall_contacts / n_spheres,
        "rebuilds": sim.n_rebuilds - rebuilds,
        "threads": sim.threads,
        "order": order,
        "parents": int(n_parents),
        "box_m": [bench_box(n_parents).length, bench_box(n_parents).width],
        "max_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        "host_steal": stolen,
    }


def format_report(r):
    return "\n".join(
        [
            f"rockshear bench ({r['particles']}): {r['bodies']} bodies, {r['spheres']} spheres",
            f"  dt                  {r['dt']:.3e} s",
            f"  steps               {r['steps']} in {r['wall_s']:.2f} s ({r['steps_per_s']:.0f}/s)"
            + (f", median of {r['repeats']}" if r["repeats"] > 1 else ""),
            f"  sphere-steps/s      {r['sphere_steps_per_s']:.3e}",
            f"  body-steps/s        {r['body_steps_per_s']:.3e}",
            f"  contacts/sphere     {r['contacts_per_sphere']:.2f}",
            f"  neighbour rebuilds  {r['rebuilds']}",
            f"  threads             {r['threads']}",
            f"  body order          {r['order']}",
            f"  peak memory         {r['max_rss_mb']:.0f} MB (max RSS of the process)",
            f"  host steal          {steal_text(r['host_steal'])}",
        ]
    )


def main(particles, steps, as_json, n_parents=N_PARENTS, repeat=1, threads=1, order="cell"):
    result = run_benchmark(particles, steps, logger.info, n_parents, repeat, threads, order)
    print(json.dumps(result) if as_json else format_report(result))
