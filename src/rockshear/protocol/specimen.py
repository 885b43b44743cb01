"""Specimen generation: from a gradation to a dense clump packing in the shear box.

1. Parent diameters: truncated Gaussian (or uniform) within [d_min, d_max], drawn until the
   solid mass reaches dry_density x box volume (the count closest to the target is kept).
2. Each parent becomes a clump of a random template and orientation, volume and mass equal
   to the parent's, placed without overlap in a column above the box floor.
3. Deposition: the column falls with the friction lowered (``deposition_friction``) under
   ``deposition_gravity_factor`` x g, free flight not damped, until the surface sinks by
   less than ``settle_creep`` x d_min per 0.05 s (a frictionless deposit creeps for a long
   time without gaining density that the plate would not give it anyway).
4. Compaction: a stress-controlled top plate presses the deposit (still frictionless) down
   to the box height (the target density), pushing harder while it advances slowly, then
   backs off to ``holding_stress_kpa``; if the deposit is already lower, nothing is pressed and the
   higher density is recorded.
5. Friction is raised to the particle value and the specimen settles under the plate, which
   is then held in place.
"""

import numpy as np

from ..dem.engine import Simulation
from ..dem.scene import Scene
from ..dem.vector import matrix_from_quaternion, quaternion_from_matrix
from ..store.specimen import Specimen
from .measurements import (
    coordination_number,
    servo_velocity,
    specimen_surface,
    unbalanced_force_ratio,
)
from .packing import place_clumps_in_column
from .shear_box import ShearBox
from .templates import default_templates, templates_from_mapping

BOX_SIZE_RULE = 7.0  # box size / largest particle, the size-effect rule the study cites


def parent_diameters(d_min, d_max, distribution, std_fraction, target_mass, solid_density, rng):
    """Diameters (m) whose total solid mass is closest to ``target_mass`` (kg)."""
    mean_mass = solid_density * np.pi / 6.0 * (0.5 * (d_min + d_max)) ** 3
    batch = int(2 * target_mass / mean_mass) + 16
    if distribution == "uniform":
        draws = rng.uniform(d_min, d_max, batch)
    elif distribution == "gaussian":
        mean, std = 0.5 * (d_min + d_max), std_fraction * (d_max - d_min)
        draws = rng.normal(mean, std, 4 * batch)
        draws = draws[(draws >= d_min) & (draws <= d_max)][:batch]  # truncated by rejection
    else:
        raise ValueError(
            f"specimen.distribution: unknown {distribution!r}; allowed: gaussian, uniform"
        )
    cumulative = np.cumsum(solid_density * np.pi / 6.0 * draws**3)
    count = int(np.argmin(np.abs(cumulative - target_mass))) + 1
    return draws[:count]


def available_templates(config):
    templates = {t.name: t for t in default_templates()}
    templates.update({t.name: t for t in templates_from_mapping(config["templates"])})
    return templates


def _deposit(sim, creep, max_time, window=0.05):
    """Run until the surface sinks by less than ``creep`` (m) in ``window`` s of time."""
    stop = sim.time + max_time
    surface = specimen_surface(sim)
    while sim.time < stop:
        sim.run(max(1, int(window / sim.dt)))
        previous, surface = surface, specimen_surface(sim)
        if previous - surface < creep and unbalanced_force_ratio(sim) < np.inf:
            break
    return surface


def _settle(sim, ratio, max_time, chunk=1000):
    """Run until the unbalanced-force ratio is below ``ratio``; returns the final ratio."""
    stop = sim.time + max_time
    current = np.inf
    while sim.time < stop:
        sim.run(chunk)
        current = unbalanced_force_ratio(sim)
        if current < ratio:
            break
    return current


def _unload_plate(sim, top, area, stress, max_velocity, interval_steps=10):
    """Back the top plate off until its stress is down to ``stress`` (Pa), then hold it there.

    Unloading releases the elastic part of the compaction (fast); waiting for the deposit to
    come to rest would not end, as a frictionless deposit keeps creeping under any load."""
    interval = interval_steps * sim.dt
    for _ in range(int(0.05 / interval)):  # at most 0.05 s
        error = float(sim.walls.force[top, 2]) / area - stress
        if error <= 0.0:
            break
        v = servo_velocity(sim, top, area, error, interval, 0.3, max_velocity)
        sim.set_wall_velocity(top, (0.0, 0.0, v))
        sim.run(interval_steps)
    sim.set_wall_velocity(top, (0.0, 0.0, 0.0))
    return float(sim.walls.force[top, 2]) / area


def _compact(sim, top, box, spec):
    """Press the frictionless deposit down to the box height with a stress-controlled plate,
    then unload it to the holding stress.

    Clumps interlock even without friction, so the compaction stress starts at
    ``compaction_stress_kpa`` and doubles whenever the plate advances by less than a fifth of
    ``compaction_velocity`` (as tamping would push harder); unloading before friction is
    raised keeps that stress from being locked into the specimen. Returns the largest
    compaction stress used (Pa).
    """
    area = box.length * box.width
    stress = 1e3 * spec["compaction_stress_kpa"]
    v_max = spec["compaction_velocity"]
    stop = sim.time + spec["max_time"]
    interval_steps = 10
    window = max(1, int(0.01 / (interval_steps * sim.dt)))  # progress test every 0.01 s
    window_time = window * interval_steps * sim.dt
    while sim.walls.centre[top, 2] > box.height and sim.time < stop:
        before = float(sim.walls.centre[top, 2])
        for _ in range(window):
            error = float(sim.walls.force[top, 2]) / area - stress
            v = servo_velocity(sim, top, area, error, interval_steps * sim.dt, 0.3, v_max)
            sim.set_wall_velocity(top, (0.0, 0.0, v))
            sim.run(interval_steps)
            if sim.walls.centre[top, 2] <= box.height:
                break
        if before - float(sim.walls.centre[top, 2]) < 0.2 * v_max * window_time:
            stress *= 2.0  # too slow (a slow creep of the damped deposit): push harder
    sim.set_wall_velocity(top, (0.0, 0.0, 0.0))
    _unload_plate(sim, top, area, 1e3 * spec["holding_stress_kpa"], v_max)
    return stress


def generate_specimen(config, gradation, seed, progress=None):
    """Generate one specimen; ``progress(message)`` is told each stage."""
    say = progress or (lambda message: None)
    if gradation not in config["gradations"]:
        raise ValueError(
            f"--gradation: unknown {gradation!r}; allowed: {sorted(config['gradations'])}"
        )
    spec, contact = config["specimen"], config["contact"]
    g = config["gradations"][gradation]
    box = ShearBox(**spec["box"], wall_height=5.0 * spec["box"]["height"])
    warnings = []
    ratio = min(box.length, box.width) / g["d_max"]
    if ratio < BOX_SIZE_RULE:
        warnings.append(
            f"box size / d_max = {ratio:.1f} < {BOX_SIZE_RULE:g}: results may show a size effect"
        )
    rng = np.random.default_rng(seed)
    volume = box.length * box.width * box.height
    target_mass = spec["dry_density"] * volume
    diameters = parent_diameters(
        g["d_min"],
        g["d_max"],
        spec["distribution"],
        spec["diameter_std_fraction"],
        target_mass,
        spec["solid_density"],
        rng,
    )
    library = available_templates(config)
    unknown = [n for n in spec["template_names"] if n not in library]
    if unknown:
        raise ValueError(f"specimen.template_names: unknown {unknown}; allowed: {sorted(library)}")
    templates = [library[n] for n in spec["template_names"]]

    scene = Scene(*box.domain())
    for t in templates:
        scene.add_template(t)
    stiffness = contact["stiffness"]
    material = dict(normal_stiffness=stiffness, friction=spec["deposition_friction"])
    say(f"placing {len(diameters)} clumps ({gradation}, seed {seed})")
    names, column_top = place_clumps_in_column(
        scene,
        box,
        diameters,
        templates,
        rng,
        spec["solid_density"],
        spec["placement_gap"],
        **material,
    )
    walls = box.add_walls(
        scene,
        column_top + 0.01,
        normal_stiffness=contact["wall_stiffness_factor"] * stiffness,
        friction=contact["wall_friction"],
    )
    sim = Simulation(
        scene,
        dt=config["engine"]["dt"],
        local_damping=contact["local_damping"],
        damp_gravity=False,
        time_step_safety=config["engine"]["time_step_safety"],
    )
    top = walls["top_plate"]
    target_ratio, max_time = spec["settle_unbalanced_force_ratio"], spec["max_time"]

    say(f"deposition under {spec['deposition_gravity_factor']:g} g (dt = {sim.dt:.3g} s)")
    sim.set_gravity((0.0, 0.0, -9.81 * spec["deposition_gravity_factor"]))
    _deposit(sim, spec["settle_creep"] * g["d_min"], max_time)
    sim.set_gravity((0.0, 0.0, -9.81))
    deposit_ratio = unbalanced_force_ratio(sim)
    deposit_height = specimen_surface(sim)

    compacted = deposit_height > box.height
    if compacted:
        say(f"compaction from {deposit_height:.4f} m to {box.height:.4f} m")
        sim.place_wall(top, (box.length / 2, box.width / 2, deposit_height))
        compaction_stress = _compact(sim, top, box, spec)
    else:
        compaction_stress = 0.0
        sim.place_wall(top, (box.length / 2, box.width / 2, box.height))
        warnings.append(
            f"the deposit settled at {deposit_height:.4f} m, below the box height: the specimen "
            "is denser than the target"
        )
    sim.set_friction(contact["friction"])
    final_ratio = _settle(sim, target_ratio, max_time)
    height = min(float(sim.walls.centre[top, 2]), specimen_surface(sim))
    solid_volume = float(np.sum(np.pi / 6.0 * diameters**3))
    mass = sim.bodies.mass.copy()
    bulk_density = float(mass.sum() / (box.length * box.width * height))

    # the template-frame orientation rebuilds each clump exactly (principal axes recomputed)
    orientation = np.empty((len(names), 4))
    for b in range(len(names)):
        body_to_world = matrix_from_quaternion(sim.bodies.quaternion[b])
        t = scene.templates[names[b]]
        axes = scene.template_properties(t.name).principal_axes  # columns: body axes
        orientation[b] = quaternion_from_matrix(body_to_world @ axes.T)
    template_index = np.array([spec["template_names"].index(n) for n in names])
    counts = {n: int(np.sum(template_index == k)) for k, n in enumerate(spec["template_names"])}
    for w in warnings:
        say(f"warning: {w}")
    metadata = dict(
        gradation=gradation,
        seed=int(seed),
        d_min=g["d_min"],
        d_max=g["d_max"],
        distribution=spec["distribution"],
        particle_count=len(names),
        target_mass=target_mass,
        specimen_mass=float(mass.sum()),
        bulk_density=bulk_density,
        target_dry_density=spec["dry_density"],
        porosity=1.0 - solid_volume / (box.length * box.width * height),
        specimen_height=height,
        deposit_height=deposit_height,
        compacted_by_top_plate=int(compacted),
        coordination_number=coordination_number(sim),
        unbalanced_force_ratio=final_ratio,
        top_plate_stress=float(sim.walls.force[top, 2]) / (box.length * box.width),
        compaction_stress=compaction_stress,
        deposit_unbalanced_force_ratio=deposit_ratio,
        deposition_friction=spec["deposition_friction"],
        friction_lowered_during_deposition=int(spec["deposition_friction"] < contact["friction"]),
        deposition_gravity_factor=spec["deposition_gravity_factor"],
        generation_stiffness=stiffness,
        generation_time=sim.time,
        generation_steps=sim.step,
        time_step=sim.dt,
        box_to_dmax_ratio=ratio,
        warnings="; ".join(warnings),
        **{f"template_count_{n}": c for n, c in counts.items()},
    )
    return Specimen(
        gradation=gradation,
        seed=int(seed),
        position=sim.bodies.position.copy(),
        template_orientation=orientation,
        template=template_index,
        parent_diameter=diameters.copy(),
        mass=mass,
        template_names=list(spec["template_names"]),
        template_members=[np.column_stack([t.centres, t.radii]) for t in templates],
        top_plate_z=float(sim.walls.centre[top, 2]),
        metadata=metadata,
    )
