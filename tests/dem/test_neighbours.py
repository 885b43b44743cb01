"""Verlet neighbour lists against brute force over all sphere pairs.

Definitions checked (``rockshear.dem.neighbours``): at a rebuild, a sphere pair (i < j,
different bodies) is listed iff |x_i - x_j| < r_i + r_j + skin, and a sphere-wall pair iff
the sphere centre is less than skin behind the wall plane and the distance to the rectangle
is below r + skin. Between rebuilds the skin criterion must keep every touching pair listed,
so the active contacts always equal the brute-force set of touching pairs. Contact history
(the stored shear force) must survive a rebuild.
"""

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scenes import add_closed_box

from rockshear.dem import state as S
from rockshear.dem.clump import scale_clump
from rockshear.dem.engine import Simulation
from rockshear.dem.scene import Scene
from rockshear.dem.vector import random_rotation
from rockshear.protocol.templates import default_templates

RHO = 2650.0
TEMPLATES = {t.name: t for t in default_templates()}
BOX = 0.03  # m, side of the walled box the hypothesis scenes live in (dense: true overlaps)


# --- brute force ------------------------------------------------------------------------------


def brute_force_pairs(positions, radius, body, margin):
    """{(i, j)}: i < j of different bodies with |x_i - x_j| < r_i + r_j + margin.

    Same arithmetic as the engine (dx*dx + dy*dy + dz*dz against the squared cutoff) so that
    no pair sits on a rounding boundary of one and not the other."""
    x = positions
    found = set()
    m = len(radius)
    for i in range(m):
        for j in range(i + 1, m):
            if body[i] == body[j]:
                continue
            dx = x[i, 0] - x[j, 0]
            dy = x[i, 1] - x[j, 1]
            dz = x[i, 2] - x[j, 2]
            cutoff = radius[i] + radius[j] + margin
            if dx * dx + dy * dy + dz * dz < cutoff * cutoff:
                found.add((i, j))
    return found


def nearest_on_wall(walls, w, p):
    d = p - walls.centre[w]
    u = d[0] * walls.axis_u[w, 0] + d[1] * walls.axis_u[w, 1] + d[2] * walls.axis_u[w, 2]
    v = d[0] * walls.axis_v[w, 0] + d[1] * walls.axis_v[w, 1] + d[2] * walls.axis_v[w, 2]
    height = d[0] * walls.normal[w, 0] + d[1] * walls.normal[w, 1] + d[2] * walls.normal[w, 2]
    u = min(max(u, -walls.half_u[w]), walls.half_u[w])
    v = min(max(v, -walls.half_v[w]), walls.half_v[w])
    q = walls.centre[w] + u * walls.axis_u[w] + v * walls.axis_v[w]
    return q, height


def brute_force_wall_pairs(positions, radius, walls, margin, touching):
    """{(sphere, wall)} listed (touching=False: within r + margin, less than margin behind
    the plane) or touching (touching=True: centre in front, distance below r)."""
    found = set()
    for s in range(len(radius)):
        for w in range(walls.centre.shape[0]):
            q, height = nearest_on_wall(walls, w, positions[s])
            d2 = float(np.sum((positions[s] - q) ** 2))
            if touching:
                if height > 0.0 and 0.0 < d2 < radius[s] ** 2:
                    found.add((s, w))
            elif height > -margin and math.sqrt(d2) < radius[s] + margin:
                found.add((s, w))
    return found


def listed_pairs(sim):
    n = sim.counters[S.N_PAIRS]
    pairs = list(zip(sim.pairs.first[:n].tolist(), sim.pairs.second[:n].tolist(), strict=True))
    assert len(pairs) == len(set(pairs)), "a pair is listed twice"
    return set(pairs)


def listed_wall_pairs(sim):
    n = sim.counters[S.N_WALL_PAIRS]
    c = sim.wall_contacts
    return set(zip(c.sphere[:n].tolist(), c.wall[:n].tolist(), strict=True))


def active_pairs(sim):
    n = sim.counters[S.N_PAIRS]
    touching = np.flatnonzero(sim.pairs.normal_force[:n] != 0.0)
    return {(int(sim.pairs.first[p]), int(sim.pairs.second[p])) for p in touching}


def active_wall_pairs(sim):
    n = sim.counters[S.N_WALL_PAIRS]
    c = sim.wall_contacts
    touching = np.flatnonzero(c.normal_force[:n] != 0.0)
    return {(int(c.sphere[k]), int(c.wall[k])) for k in touching}


def step_and_check_every_contact(sim):
    """One step; its active contacts must be the brute-force touching pairs at the positions
    its forces were computed from (those before the step)."""
    s = sim.spheres
    before = s.position.copy()
    sim.run(1)
    assert active_pairs(sim) == brute_force_pairs(before, s.radius, s.body, 0.0)
    assert active_wall_pairs(sim) == brute_force_wall_pairs(
        before, s.radius, sim.walls, 0.0, touching=True
    )


# --- random scenes ----------------------------------------------------------------------------


def random_scene(seed, n_spheres, n_clumps, r_min, r_ratio, speed, max_overlap=0.3, kn=1e8):
    """Spheres and clumps at random in a closed box, placed by rejection so that no two
    bodies overlap by more than ``max_overlap`` of the smaller radius (the guard stops at
    0.5) and no member pokes through a wall; bodies do overlap, so true contacts exist.
    ``kn`` is the bodies' normal stiffness (walls 10 kn)."""
    rng = np.random.default_rng(seed)
    half = BOX / 2
    scene = Scene((-half - 0.01,) * 3, (half + 0.01,) * 3)
    add_closed_box(scene, half, kn=10 * kn)
    for template in TEMPLATES.values():
        scene.add_template(template)
    names = list(TEMPLATES)
    placed_x, placed_r = np.empty((0, 3)), np.empty(0)
    kinds = ["sphere"] * n_spheres + ["clump"] * n_clumps
    rng.shuffle(kinds)
    for kind in kinds:
        size = r_min * rng.uniform(1.0, r_ratio)
        rotation = random_rotation(rng)
        if kind == "clump":
            name = names[int(rng.integers(len(names)))]
            volume = 4.0 / 3.0 * math.pi * size**3
            clump = scale_clump(TEMPLATES[name], volume, RHO)
            members = (rotation @ clump.template_to_body.T @ clump.offsets.T).T
            radii = clump.radii
        else:
            members, radii = np.zeros((1, 3)), np.array([size])
        for _ in range(200):
            centre = rng.uniform(-half, half, 3)
            x = centre + members
            if np.any(np.abs(x) + radii[:, None] > half):
                continue
            if placed_r.size:
                d = np.linalg.norm(x[:, None, :] - placed_x[None, :, :], axis=2)
                overlap = radii[:, None] + placed_r[None, :] - d
                if np.any(overlap > max_overlap * np.minimum(radii[:, None], placed_r[None, :])):
                    continue
            break
        else:
            continue  # no room: fewer bodies
        velocity = rng.normal(0.0, speed, 3)
        spin = rng.normal(0.0, speed / size, 3)
        if kind == "clump":
            scene.add_clump(
                name,
                centre,
                volume,
                RHO,
                rotation=rotation,
                velocity=velocity,
                angular_velocity=spin,
                normal_stiffness=kn,
            )
        else:
            scene.add_sphere(
                centre, size, RHO, velocity=velocity, angular_velocity=spin, normal_stiffness=kn
            )
        placed_x = np.vstack([placed_x, x])
        placed_r = np.concatenate([placed_r, radii])
    return scene


scenes = st.fixed_dictionaries(
    {
        "seed": st.integers(0, 2**32 - 1),
        "n_spheres": st.integers(0, 30),
        "n_clumps": st.integers(0, 10),
        "r_min": st.floats(0.002, 0.004),
        "r_ratio": st.floats(1.0, 2.0),
        "speed": st.floats(0.0, 0.5),
    }
).filter(lambda d: d["n_spheres"] + d["n_clumps"] >= 2)

# skin as a multiple of the mean radius: from tight to far beyond the default (0.1); the
# large values make the lists outgrow their initial capacity (8 m + 64 pairs, m + 64 walls)
skins = st.floats(0.02, 8.0)

HYPOTHESIS = settings(
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


@HYPOTHESIS
@given(scene=scenes, skin_ratio=skins, n_steps=st.integers(1, 5))
def test_verlet_list_is_exactly_the_pairs_within_reach_plus_skin_at_the_rebuild(
    scene, skin_ratio, n_steps
):
    built = random_scene(**scene)
    if built.n_bodies < 2:
        return
    probe = Simulation(built)
    skin = skin_ratio * float(probe.spheres.radius.mean())
    sim = Simulation(built, skin=skin)
    sim.run(n_steps)  # the first step rebuilds; later ones may or may not
    s = sim.spheres
    at_rebuild = brute_force_pairs(s.position_at_rebuild, s.radius, s.body, sim.params.skin)
    listed = listed_pairs(sim)
    assert listed == at_rebuild
    assert all(s.body[i] != s.body[j] for i, j in listed)  # never inside one clump
    walls = brute_force_wall_pairs(
        s.position_at_rebuild, s.radius, sim.walls, sim.params.skin, touching=False
    )
    assert listed_wall_pairs(sim) == walls
    # whatever overlaps now is listed (the skin criterion held since the rebuild)
    overlapping = brute_force_pairs(s.position, s.radius, s.body, 0.0)
    assert overlapping <= listed
    assert brute_force_wall_pairs(s.position, s.radius, sim.walls, 0.0, True) <= walls


@HYPOTHESIS
@given(scene=scenes, skin_ratio=st.floats(0.02, 0.3))
def test_no_contact_is_ever_missed_across_many_rebuilds(scene, skin_ratio):
    """Bodies fall and pile up in the closed box; at checkpoints the active contacts
    (nonzero normal force) equal the brute-force touching pairs at the positions the forces
    were computed from (the step before). Soft springs (kn = 1e6 N/m) and 100 g let the pile
    form within the 3000 steps, so contacts are live while the lists are rebuilt (the
    overlaps stay ~5 % of r per layer); initial overlaps are kept to 2 % of r."""
    built = random_scene(**scene, max_overlap=0.02, kn=1e6)
    if built.n_bodies < 2:
        return
    probe = Simulation(built)
    skin = skin_ratio * float(probe.spheres.radius.mean())
    sim = Simulation(built, skin=skin, local_damping=0.3, gravity=(0.0, 0.0, -981.0))
    for _ in range(10):
        sim.run(299)
        step_and_check_every_contact(sim)
    # 3000 steps of >= 1.4 us at 100 g: a fall of >= 8 mm; the skin / 2 is <= 1.2 mm
    assert sim.n_rebuilds > 1


def test_lists_that_outgrow_their_capacity_are_grown_and_stay_exact():
    """60 spheres in a small closed box with a skin as large as the box: every pair and
    every sphere-wall pair is a candidate (1770 pairs > 8 m + 64 = 544, 360 > m + 64)."""
    rng = np.random.default_rng(5)
    half = 0.02
    scene = Scene((-0.03,) * 3, (0.03,) * 3)
    add_closed_box(scene, half)
    grid = np.linspace(-half + 0.004, half - 0.004, 4)
    slots = [(x, y, z) for x in grid for y in grid for z in grid]
    for k in rng.permutation(len(slots))[:60]:
        scene.add_sphere(slots[k], rng.uniform(0.0025, 0.0035), RHO, velocity=rng.normal(0, 0.3, 3))
    sim = Simulation(scene, skin=0.08)
    sim.run(50)
    s = sim.spheres
    listed = listed_pairs(sim)
    assert len(listed) == 60 * 59 // 2
    assert listed == brute_force_pairs(s.position_at_rebuild, s.radius, s.body, sim.params.skin)
    assert len(listed_wall_pairs(sim)) == 6 * 60
    before = s.position.copy()
    sim.run(1)
    assert active_pairs(sim) == brute_force_pairs(before, s.radius, s.body, 0.0)
    assert active_wall_pairs(sim) == brute_force_wall_pairs(
        before, s.radius, sim.walls, 0.0, touching=True
    )


# --- clumps never touch themselves -------------------------------------------------------------


def test_overlapping_members_of_one_clump_are_never_paired():
    """Every default template has overlapping members; alone, a clump has no pair at all,
    even with a skin of ten radii, while it tumbles onto a floor."""
    scene = Scene((-0.05, -0.05, -0.01), (0.05, 0.05, 0.1))
    for template in TEMPLATES.values():
        scene.add_template(template)
    scene.add_wall((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), 0.05, 0.05)
    volume = 4.0 / 3.0 * math.pi * 0.005**3
    rng = np.random.default_rng(2)
    for k, name in enumerate(TEMPLATES):
        offsets = scale_clump(TEMPLATES[name], volume, RHO).offsets
        d = np.linalg.norm(offsets[:, None] - offsets[None], axis=2)
        assert np.any(d[np.triu_indices(len(offsets), 1)] < 0.9 * 2 * 0.005)  # they overlap
        scene.add_clump(
            name,
            (-0.03 + 0.02 * k, 0.0, 0.02),
            volume,
            RHO,
            rotation=random_rotation(rng),
            angular_velocity=rng.normal(0.0, 50.0, 3),
        )
    sim = Simulation(scene, skin=0.002)
    for _ in range(20):
        sim.run(500)
        s = sim.spheres
        assert all(s.body[i] != s.body[j] for i, j in listed_pairs(sim))
    # the lone-clump case, with a huge skin: nothing to list
    lone = Scene((-0.05,) * 3, (0.05,) * 3)
    lone.add_template(TEMPLATES["angular"])
    lone.add_clump("angular", (0.0, 0.0, 0.0), volume, RHO)
    sim = Simulation(lone, skin=0.05)
    sim.run(10)
    assert sim.counters[S.N_PAIRS] == 0


# --- growing bodies (radius expansion) ---------------------------------------------------------


def test_two_spheres_grown_into_contact_are_listed_without_moving():
    """Two spheres at rest, their gap 1.5 skins: not listed. Grown by 0.08 skin per step, they
    close the gap by 1.6 skins in 10 steps without moving, so only the growth in the skin
    criterion can list the pair: it must touch at the end (a list kept from the start misses
    it)."""
    scene = Scene((-0.1,) * 3, (0.1,) * 3)
    radius, skin = 0.01, 0.001
    scene.add_sphere((-radius - 0.75 * skin, 0.0, 0.0), radius, RHO)
    scene.add_sphere((radius + 0.75 * skin, 0.0, 0.0), radius, RHO)
    sim = Simulation(scene, skin=skin, gravity=(0.0, 0.0, 0.0))
    sim.run(1)
    assert sim.counters[S.N_PAIRS] == 0
    rebuilds = sim.n_rebuilds
    for _ in range(10):
        sim.scale_bodies(1.0 + 0.08 * skin / float(sim.spheres.radius.max()))
        sim.run(1)
    assert 2 * float(sim.spheres.radius[0]) > 0.02 + 1.5 * skin  # they overlap now
    assert sim.n_rebuilds == rebuilds + 1  # once, when the growth passed skin / 2
    assert active_pairs(sim) == {(0, 1)}


@HYPOTHESIS
@given(scene=scenes, skin_ratio=st.floats(0.02, 0.3))
def test_growing_bodies_never_miss_a_contact_and_reuse_their_lists(scene, skin_ratio):
    """Radius expansion: the bodies, at rest at first, grow (or shrink) by up to 0.06 % at a
    time, 300 times, and step twice after each; at the second step the active contacts must
    equal the brute-force touching pairs at the positions and radii its forces came from, and
    the lists must be rebuilt less often than the bodies were scaled."""
    built = random_scene(**{**scene, "speed": 0.0}, max_overlap=0.02, kn=1e6)
    if built.n_bodies < 2:
        return
    probe = Simulation(built)
    skin = skin_ratio * float(probe.spheres.radius.mean())
    sim = Simulation(built, skin=skin, local_damping=0.3, gravity=(0.0, 0.0, 0.0))
    rng = np.random.default_rng(scene["seed"])
    sim.run(1)
    start = sim.n_rebuilds
    n_scalings = 300
    for _ in range(n_scalings):
        sim.scale_bodies(1.0 + rng.uniform(-2e-4, 6e-4))
        sim.run(1)
        step_and_check_every_contact(sim)
    assert sim.n_rebuilds - start < n_scalings


# --- contact history across a rebuild -----------------------------------------------------------


def sheared_packing():
    """27 spheres squeezed into a closed box whose lid slides sideways: sheared contacts
    between spheres and with the walls, all carrying shear springs."""
    rng = np.random.default_rng(8)
    half = 0.025
    scene = Scene((-0.04,) * 3, (0.04,) * 3)
    add_closed_box(scene, half, friction=0.5)
    spacing = 2 * half / 3
    for i in range(3):
        for j in range(3):
            for k in range(3):
                position = -half + (np.array([i, j, k]) + 0.5) * spacing
                position += rng.uniform(-0.02, 0.02, 3) * spacing
                scene.add_sphere(position, rng.uniform(0.5, 0.53) * spacing, RHO, friction=0.5)
    sim = Simulation(scene, local_damping=0.5)
    sim.run(3_000)  # settle the squeeze
    sim.set_wall_velocity(1, (0.05, 0.0, 0.0))  # the lid (normal -z) shears the packing
    sim.run(2_000)
    return sim


def shear_by_pair(sim):
    n = sim.counters[S.N_PAIRS]
    p = sim.pairs
    return {
        (int(p.first[k]), int(p.second[k])): p.shear_force[k].copy()
        for k in range(n)
        if p.normal_force[k] != 0.0
    }


def shear_by_wall_pair(sim):
    n = sim.counters[S.N_WALL_PAIRS]
    c = sim.wall_contacts
    return {
        (int(c.sphere[k]), int(c.wall[k])): c.shear_force[k].copy()
        for k in range(n)
        if c.normal_force[k] != 0.0
    }


def test_shear_force_history_survives_a_forced_rebuild():
    """Two identical runs; one is made to rebuild its lists before the next step. The
    stored shear forces after that step must equal those of the run that did not rebuild:
    the rebuild neither drops nor alters a contact's history (the one-step increment is
    the same in both). Checked at three instants of the shearing."""
    for extra_steps in (0, 150, 400):
        plain, rebuilt = sheared_packing(), sheared_packing()
        plain.run(extra_steps)
        rebuilt.run(extra_steps)
        before = shear_by_pair(plain)
        rebuilds = rebuilt.n_rebuilds
        rebuilt.counters[S.NEED_REBUILD] = 1
        plain.run(1)
        rebuilt.run(1)
        assert rebuilt.n_rebuilds == rebuilds + 1
        a, b = shear_by_pair(plain), shear_by_pair(rebuilt)
        assert len(a) > 20 and a.keys() == b.keys()
        # same positions, velocities and carried-over history, same arithmetic: the
        # one-step update is bit-identical (only the later summation order may differ)
        for key in a:
            assert np.array_equal(b[key], a[key]), key
        wa, wb = shear_by_wall_pair(plain), shear_by_wall_pair(rebuilt)
        assert len(wa) > 10 and wa.keys() == wb.keys()
        for key in wa:
            assert np.array_equal(wb[key], wa[key]), key
        # the history is real: the springs are loaded, and one step changed them by a
        # small increment only (a reset would have dropped them to Ks |v_t| dt)
        magnitude = np.array([np.linalg.norm(v) for v in a.values()])
        assert np.median(magnitude) > 0.0
        change = [np.linalg.norm(a[k] - before[k]) for k in a if k in before]
        assert np.median(change) < 0.1 * np.median(magnitude)
