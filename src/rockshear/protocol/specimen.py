"""Specimen generation: from a gradation to a clump packing at the dry density in the shear
box, with a bounded stress history.

1. Parent diameters: truncated Gaussian (or uniform) within [d_min, d_max], drawn until the
   solid mass reaches dry_density x box volume (the count closest to the target is kept).
2. Each parent becomes a clump of a random template and orientation, volume and mass equal
   to the parent's.
3. ``specimen.method`` brings them to the target porosity at the box height:
   - ``radius_expansion`` (the study's way, PFC's): clumps placed at ``initial_scale`` x size
     at random in the closed box, grown to their size at ``growth_friction`` without gravity;
   - ``friction_reduction`` (YADE's triaxial tutorial, with growth as the compaction): the
     same growth starting at the particle friction, lowered by ``friction_reduction_factor``
     whenever the packing jams before the clumps reach their size;
   - ``deposit``: a column deposited under ``deposition_gravity_factor`` x g at
     ``deposition_friction`` to rest, then pressed by the plate down to the box height.
4. Friction is set to the particle value on every contact and the specimen settles under
   gravity and the plate at ``holding_stress_kpa``.

No wall or plate stress should exceed ``preparation_stress_kpa`` on the way (growth and
plate are servo-controlled at SERVO_FRACTION of it); the largest is recorded as
``max_preparation_stress`` (Pa) and warned when above, with the porosity reached and its miss
of the target.
"""

import numpy as np

from ..dem.engine import Simulation
from ..dem.scene import Scene
from ..dem.vector import matrix_from_quaternion, quaternion_from_matrix
from ..store.specimen import Specimen
from .measurements import (
    coordination_number,
    mechanical_coordination_number,
    servo_velocity,
    specimen_surface,
    unbalanced_force_ratio,
)
from .packing import place_clumps_in_box, place_clumps_in_column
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


SPECIMEN_WALLS = (
    "bottom",
    "lower_front",
    "lower_back",
    "lower_left",
    "lower_right",
    "upper_front",
    "upper_back",
    "upper_left",
    "upper_right",
    "top_plate",
)
METHODS = ("radius_expansion", "friction_reduction", "deposit")
SETTLING_SPEED = 0.01  # m/s, the fastest the plate moves while the specimen settles
# growth and plate aim at this fraction of specimen.preparation_stress_kpa: their stress
# fluctuates up to about twice the aim (radius expansion of gradation C at 0.5: 37-53 kPa
# under a 50 kPa bound)
SERVO_FRACTION = 0.4


class StressHistory:
    """The normal stress on every wall of the specimen, sampled through the preparation.

    A wall's stress is its compressive normal force -F.n over the part of it the specimen can
    load: the plate and the bottom L x B, a side wall its length times the height of specimen
    it faces (lower walls the lower half, upper walls up to the plate). The largest sample is
    the specimen's stress history (``max_preparation_stress``, Pa): a specimen loaded beyond
    the test stress and unloaded is overconsolidated."""

    def __init__(self, sim, walls, box):
        self.sim, self.box = sim, box
        self.ids = np.array([walls[n] for n in SPECIMEN_WALLS])
        self.top = walls["top_plate"]
        self.largest = 0.0
        self.largest_plate = 0.0

    def stresses(self):
        sim, box = self.sim, self.box
        force = -np.einsum("ij,ij->i", sim.walls.force[self.ids], sim.walls.normal[self.ids])
        upper = max(float(sim.walls.centre[self.top, 2]) - box.shear_plane, 1e-9)
        side = np.array([box.width, box.length, box.length, box.width])  # front back left right
        floor = box.length * box.width
        area = np.concatenate([[floor], side * box.shear_plane, side * upper, [floor]])
        return force / area

    def sample(self):
        """The present stresses (Pa); returns (largest wall stress, plate stress)."""
        stress = self.stresses()
        plate = float(stress[-1])
        self.largest = max(self.largest, float(stress.max()))
        self.largest_plate = max(self.largest_plate, plate)
        return float(stress.max()), plate


class PlateServo:
    """Stress control of the top plate during preparation, never below ``floor`` (m).

    PFC's servo v = alpha A e / (K dt_servo) (``measurements.servo_velocity``) assumes a rigid
    specimen, so it creeps into a loose one; an integral term (time ``integral_time``) makes up
    for it: the plate speeds up while the error persists. Clipped at ``max_velocity``; the
    integral does not wind up while clipped or at the floor."""

    def __init__(self, sim, top, area, max_velocity, floor, interval_steps=10):
        self.sim, self.top, self.area = sim, top, area
        self.max_velocity, self.floor = max_velocity, floor
        self.interval_steps = interval_steps
        self.integral = 0.0
        self.integral_time = 0.01  # s

    def step(self, target, stress):
        sim, top = self.sim, self.top
        interval = self.interval_steps * sim.dt
        error = stress - target
        integral = self.integral + error * interval
        v = servo_velocity(
            sim,
            top,
            self.area,
            error + integral / self.integral_time,
            interval,
            0.3,
            self.max_velocity,
        )
        at_floor = float(sim.walls.centre[top, 2]) <= self.floor and v < 0.0
        if at_floor:
            v = 0.0
            sim.walls.centre[top, 2] = max(float(sim.walls.centre[top, 2]), self.floor)
        if abs(v) < self.max_velocity and not at_floor:
            self.integral = integral
        sim.set_wall_velocity(top, (0.0, 0.0, v))
        sim.run(self.interval_steps)

    def hold(self):
        self.sim.set_wall_velocity(self.top, (0.0, 0.0, 0.0))
        self.integral = 0.0


def _grow(sim, history, servo, box, spec, bound, say):
    """Radius expansion in the closed box: grow the clumps from ``initial_scale`` to their
    parent size, the plate held at the box height (the target porosity is then met exactly).

    Each interval of ``interval_steps`` the length scale s of every clump changes by
    ds = min(ds_v, r (1 - s)) (1 - sigma / sigma_t), r = 2e-3, ds_v the step at which a
    surface moves at ``specimen.growth_speed``, sigma the largest wall stress and
    sigma_t = SERVO_FRACTION x the bound:
    the growth slows as the clumps near their size (a jammed packing gains ~1e8 Pa per unit
    of ds, so ds must be ~1e-5 by then) and reverses while the stress is above sigma_t, which
    relieves overlaps at once. Within 1e-5 of the parent size, the steering stress below
    sigma_t, the clumps take it.

    A packing that jams below the parent size at this friction stalls at sigma_t or creeps
    (grows by less than 2e-3 per 0.05 s under load); the friction is then lowered by
    ``friction_reduction_factor`` (YADE's triaxial tutorial, with growth as the compaction).
    The two methods differ in the friction they start from: ``growth_friction`` or the
    particle friction. With the friction below 1e-3, or after ``specimen.max_time``, the
    plate yields instead: it is servo-held at sigma_t / 2, never below the box height, the
    growth steered by the plate's stress, and the clumps finish growing in a
    taller specimen whose miss of the target porosity is recorded. Returns the friction used
    last."""
    interval_steps = servo.interval_steps
    rate = 2e-3
    scale = spec["initial_scale"]
    target = SERVO_FRACTION * bound
    radius = float(np.mean(sim.spheres.radius)) / scale  # of the grown members
    largest_ds = spec["growth_speed"] * interval_steps * sim.dt / radius
    friction = float(sim.spheres.friction[0])
    stop = sim.time + spec["max_time"]
    window = max(1, int(0.05 / (interval_steps * sim.dt)))  # stall test every 0.05 s
    intervals = 0
    window_start = scale
    yielding = False

    def yield_plate(reason):
        # the plate rises as the clumps grow, no faster: a plate off the specimen would
        # otherwise come back at the compaction velocity, hit it and lift off again, every
        # other interval, its stress averaging sigma_t so that the growth stalls (C seed 4)
        servo.max_velocity = min(servo.max_velocity, spec["growth_speed"])
        porosity = 1.0 - (1.0 - _target_porosity(spec)) * scale**3
        say(
            f"{reason} at {scale:.4f} x size (porosity {porosity:.4f}, friction {friction:.3g}, "
            f"{target / 1e3:g} kPa): the plate yields, the specimen will be looser than the "
            "target"
        )
        return True

    while scale < 1.0:
        if sim.time > stop:
            if yielding:
                raise RuntimeError(
                    f"radius expansion: the clumps reached {scale:.4f} x their size in "
                    f"2 x specimen.max_time = {2 * spec['max_time']} s"
                )
            yielding = yield_plate(f"still growing after {spec['max_time']} s")
            stop = sim.time + spec["max_time"]
        largest, plate = history.sample()
        # yielding, the plate's stress steers the growth (the side walls may carry more, up
        # to 0.8 of the bound, while the packing flows up)
        steering = plate if yielding and largest < 0.8 * bound else largest
        ds = min(largest_ds, rate * (1.0 - scale)) * (1.0 - steering / target)
        ds = max(ds, -largest_ds)
        grown = 1.0 if scale + ds > 1.0 - 1e-5 and steering < target else scale + ds
        sim.scale_bodies(grown / scale)
        scale = grown
        if yielding:
            servo.step(0.5 * target, plate)  # below sigma_t, so that the growth goes on
        else:
            sim.run(interval_steps)
        intervals += 1
        if intervals % window:
            continue
        progress, window_start = scale - window_start, scale
        loaded = largest > 0.5 * target
        if intervals % (10 * window) == 0:
            say(
                f"t = {sim.time:.2f} s: clumps at {scale:.4f} x size, largest wall stress "
                f"{largest / 1e3:.1f} kPa, friction {friction:.3g}"
            )
        if yielding:
            continue
        # stalled: no growth at all; creeping: loaded and slower than 2e-3 per window (the
        # friction holds the packing: growing through it would take tens of seconds)
        if loaded and progress < 2e-3 and friction > 1e-3:
            friction *= spec["friction_reduction_factor"]
            sim.set_friction(friction)
            porosity = 1.0 - (1.0 - _target_porosity(spec)) * scale**3
            say(f"jammed at porosity {porosity:.4f}: friction lowered to {friction:.3f}")
        elif progress < 1e-5:
            yielding = yield_plate("jammed")
            stop = sim.time + spec["max_time"]  # the yielding plate has its own max_time
    servo.hold()
    return friction


def _target_porosity(spec):
    return 1.0 - spec["dry_density"] / spec["solid_density"]


def _deposit(sim, history, box, spec, max_time, window=0.05):
    """The column falls under ``deposition_gravity_factor`` x g until the surface sinks by less
    than ``settle_creep`` x d_min in ``window`` s and the deposit is near rest."""
    creep = spec["settle_creep"] * float(np.min(sim.spheres.radius)) * 2.0
    stop = sim.time + max_time
    surface = specimen_surface(sim)
    while sim.time < stop:
        for _ in range(10):
            sim.run(max(1, int(window / (10 * sim.dt))))
            history.sample()
        previous, surface = surface, specimen_surface(sim)
        if previous - surface < creep and unbalanced_force_ratio(sim) < 0.05:
            break
    return surface


def _press(sim, history, servo, box, bound, max_time, speed):
    """Compaction by the plate at SERVO_FRACTION x the bound down to the box height, or until the
    deposit stands still under it (the plate moves less than 1e-5 m in 0.05 s with the
    unbalanced-force ratio below 0.05), or the time limit: ``max_time`` beyond the time
    the plate needs to reach the box height.

    The plate moves no faster than ``speed`` (m/s): a faster plate loads the jamming
    skeleton faster than its servo can follow, and its stress overshoots the bound while
    the servo aims at SERVO_FRACTION of it (docs/preparation.md)."""
    target = SERVO_FRACTION * bound
    servo.max_velocity = min(servo.max_velocity, speed)
    travel = float(sim.walls.centre[servo.top, 2]) - box.height
    stop = sim.time + max_time + max(travel, 0.0) / servo.max_velocity
    check = max(1, int(0.05 / (servo.interval_steps * sim.dt)))
    k = 0
    last = float(sim.walls.centre[servo.top, 2])
    while sim.time < stop and float(sim.walls.centre[servo.top, 2]) > box.height + 1e-9:
        _, plate = history.sample()
        servo.step(target, plate)
        k += 1
        if k % check == 0:
            height = float(sim.walls.centre[servo.top, 2])
            if abs(last - height) < 1e-5 and unbalanced_force_ratio(sim) < 0.05:
                break
            last = height
    servo.hold()


def _settle(sim, history, servo, holding_stress, ratio, max_time):
    """Run under the plate at the holding stress until the unbalanced-force ratio is below
    ``ratio``; returns the final ratio.

    The plate follows the specimen down (no floor) at SETTLING_SPEED at most: a plate left
    above the specimen (by a yield, or by the packing sinking under gravity) would otherwise
    meet it at the compaction velocity and overshoot the bound many times (C: 364 kPa at
    0.2 m/s against 50 kPa)."""
    servo.floor = 0.0
    servo.max_velocity = min(servo.max_velocity, SETTLING_SPEED)
    stop = sim.time + max_time
    current = np.inf
    check = max(1, int(0.005 / (servo.interval_steps * sim.dt)))
    k = 0
    while sim.time < stop:
        _, plate = history.sample()
        servo.step(holding_stress, plate)
        k += 1
        if k % check == 0:
            current = unbalanced_force_ratio(sim)
            if current < ratio:
                break
    servo.hold()
    return current


def _build_scene(box, diameters, templates, spec, stiffness, friction, rng, method):
    """The box and the clumps: at ``initial_scale`` x size spread through the box (radius
    expansion, friction reduction), or full size in a column above it (deposit)."""
    scene = Scene(*box.domain())
    for t in templates:
        scene.add_template(t)
    material = dict(normal_stiffness=stiffness, friction=friction)
    if method == "deposit":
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
        plate_z = column_top + 0.01
    else:
        names = place_clumps_in_box(
            scene,
            box,
            diameters,
            templates,
            rng,
            spec["solid_density"],
            spec["initial_scale"],
            spec["placement_gap"],
            **material,
        )
        plate_z = box.height
    return scene, names, plate_z


def _preparation_simulation(scene, config, scale):
    """The engine on the scene, its time step that of the grown clumps.

    Masses and lever arms scale together, so the critical step grows as scale^1.5 with the
    clumps; the step of the parent-size clumps is stable (0.85 of critical at the default
    initial scale 0.7 and ``specimen.time_step_safety`` 0.5) while they grow, and keeps the
    preparation cheap. The runs' ``engine.time_step_safety`` does not enter."""
    engine, contact = config["engine"], config["contact"]
    options = dict(local_damping=contact["local_damping"], damp_gravity=False)
    dt = engine["dt"]
    if dt is None:
        small = Simulation(scene, **options)
        critical = small.critical_dt / scale**1.5
        dt = min(config["specimen"]["time_step_safety"] * critical, small.critical_dt)
    return Simulation(scene, dt=dt, threads=engine.get("threads", 1), **options)


def _checked_request(config, gradation):
    """The gradation's entry, the method and the templates, each refused with the allowed
    values when the config does not hold it."""
    if gradation not in config["gradations"]:
        raise ValueError(
            f"--gradation: unknown {gradation!r}; allowed: {sorted(config['gradations'])}"
        )
    spec = config["specimen"]
    method = spec["method"]
    if method not in METHODS:
        raise ValueError(f"specimen.method: unknown {method!r}; allowed: {list(METHODS)}")
    library = available_templates(config)
    unknown = [n for n in spec["template_names"] if n not in library]
    if unknown:
        raise ValueError(f"specimen.template_names: unknown {unknown}; allowed: {sorted(library)}")
    return config["gradations"][gradation], method, [library[n] for n in spec["template_names"]]


def _box_size_warnings(box, g):
    """(box size / d_max, the warning when it is below the study's rule)."""
    ratio = min(box.length, box.width) / g["d_max"]
    if ratio < BOX_SIZE_RULE:
        return ratio, [
            f"box size / d_max = {ratio:.1f} < {BOX_SIZE_RULE:g}: results may show a size effect"
        ]
    return ratio, []


def _starting_friction(method, spec, contact):
    """The particle friction the method starts from."""
    return {
        "radius_expansion": spec["growth_friction"],
        "friction_reduction": contact["friction"],
        "deposit": spec["deposition_friction"],
    }[method]


def _placed(box, diameters, templates, config, friction, rng, method, column):
    """The clumps placed in the box with its walls, and the engine on them, bodies renumbered
    by cell (placement is random in space; neighbours then share cache lines). Returns
    (sim, scene, walls, template name per body, diameter per body)."""
    spec, contact = config["specimen"], config["contact"]
    stiffness = contact["stiffness"]
    scene, names, plate_z = _build_scene(
        box, diameters, templates, spec, stiffness, friction, rng, method
    )
    walls = box.add_walls(
        scene,
        plate_z,
        normal_stiffness=contact["wall_stiffness_factor"] * stiffness,
        friction=contact["wall_friction"],
    )
    sim = _preparation_simulation(scene, config, 1.0 if column else spec["initial_scale"])
    order = sim.sort_bodies_by_cell()
    return sim, scene, walls, [names[k] for k in order], diameters[order]


def _deposited_and_pressed(sim, history, servo, box, spec, bound, say):
    """The deposit method: a column at rest under ``deposition_gravity_factor`` x g, then
    pressed down to the box height; returns the deposit's height."""
    top = servo.top
    factor = spec["deposition_gravity_factor"]
    say(f"deposition under {factor:g} g (dt = {sim.dt:.3g} s)")
    sim.set_gravity((0.0, 0.0, -9.81 * factor))
    deposit_height = _deposit(sim, history, box, spec, spec["max_time"])
    sim.set_gravity((0.0, 0.0, -9.81))
    if deposit_height > box.height:
        say(f"compaction from {deposit_height:.4f} m to {box.height:.4f} m")
        sim.place_wall(top, (box.length / 2, box.width / 2, deposit_height))
        # no faster than a growing clump's surface moves in radius expansion
        _press(sim, history, servo, box, bound, spec["max_time"], spec["growth_speed"])
    else:
        sim.place_wall(top, (box.length / 2, box.width / 2, box.height))
    return deposit_height


def _grown(sim, history, servo, box, spec, bound, friction, say):
    """Radius expansion and friction reduction: the clumps grown in place without gravity;
    returns the friction used last."""
    say(
        f"radius expansion from {spec['initial_scale']:g} x size, friction "
        f"{friction:g} (dt = {sim.dt:.3g} s)"
    )
    sim.set_gravity((0.0, 0.0, 0.0))  # grown in place, then settled under gravity
    last_friction = _grow(sim, history, servo, box, spec, bound, say)
    sim.set_gravity((0.0, 0.0, -9.81))
    return last_friction


def _packing_state(sim, box, top, diameters, spec, warnings):
    """Height, mass per body, bulk density, porosity and target porosity of the settled
    specimen; the porosity's miss of the target is added to ``warnings``."""
    height = min(float(sim.walls.centre[top, 2]), specimen_surface(sim))
    solid_volume = float(np.sum(np.pi / 6.0 * diameters**3))
    mass = sim.bodies.mass.copy()
    bulk_density = float(mass.sum() / (box.length * box.width * height))
    porosity = 1.0 - solid_volume / (box.length * box.width * height)
    target_porosity = _target_porosity(spec)
    if abs(porosity - target_porosity) > spec["porosity_tolerance"]:
        warnings.append(
            f"porosity {porosity:.4f} misses the target {target_porosity:.4f} by "
            f"{porosity - target_porosity:+.4f} (tolerance {spec['porosity_tolerance']:g})"
        )
    return height, mass, bulk_density, porosity, target_porosity


def _template_orientations(sim, scene, names):
    """Each clump's orientation in its template's frame, which rebuilds it exactly (the
    principal axes are recomputed from the template)."""
    orientation = np.empty((len(names), 4))
    for b in range(len(names)):
        body_to_world = matrix_from_quaternion(sim.bodies.quaternion[b])
        t = scene.templates[names[b]]
        axes = scene.template_properties(t.name).principal_axes  # columns: body axes
        orientation[b] = quaternion_from_matrix(body_to_world @ axes.T)
    return orientation


def generate_specimen(config, gradation, seed, progress=None):
    """Generate one specimen; ``progress(message)`` is told each stage: the parents drawn and
    placed as clumps, compacted by ``specimen.method`` within the stress bound, settled under
    full friction and the holding plate, then measured."""
    say = progress or (lambda message: None)
    g, method, templates = _checked_request(config, gradation)
    spec, contact = config["specimen"], config["contact"]
    column = method == "deposit"
    box = ShearBox(**spec["box"], wall_height=(5.0 if column else 1.5) * spec["box"]["height"])
    ratio, warnings = _box_size_warnings(box, g)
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
    first_friction = _starting_friction(method, spec, contact)
    say(f"placing {len(diameters)} clumps ({gradation}, seed {seed}, {method})")
    sim, scene, walls, names, diameters = _placed(
        box, diameters, templates, config, first_friction, rng, method, column
    )
    top = walls["top_plate"]
    area = box.length * box.width
    bound = 1e3 * spec["preparation_stress_kpa"]
    history = StressHistory(sim, walls, box)
    servo = PlateServo(sim, top, area, spec["compaction_velocity"], floor=box.height)
    if column:
        last_friction = first_friction
        deposit_height = _deposited_and_pressed(sim, history, servo, box, spec, bound, say)
    else:
        deposit_height = float("nan")
        last_friction = _grown(sim, history, servo, box, spec, bound, first_friction, say)
    say(f"prepared at t = {sim.time:.3f} s: largest stress {history.largest / 1e3:.1f} kPa")
    sim.set_friction(contact["friction"])
    final_ratio = _settle(
        sim,
        history,
        servo,
        1e3 * spec["holding_stress_kpa"],
        spec["settle_unbalanced_force_ratio"],
        spec["max_time"],
    )
    height, mass, bulk_density, porosity, target_porosity = _packing_state(
        sim, box, top, diameters, spec, warnings
    )
    if history.largest > bound * (1 + 1e-9):
        warnings.append(
            f"the preparation stress reached {history.largest / 1e3:.1f} kPa, above "
            f"specimen.preparation_stress_kpa = {spec['preparation_stress_kpa']:g}"
        )
    orientation = _template_orientations(sim, scene, names)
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
        preparation_method=method,
        particle_count=len(names),
        target_mass=target_mass,
        specimen_mass=float(mass.sum()),
        bulk_density=bulk_density,
        target_dry_density=spec["dry_density"],
        dry_density_source=spec["density_source"],
        porosity=porosity,
        target_porosity=target_porosity,
        porosity_error=porosity - target_porosity,
        specimen_height=height,
        deposit_height=deposit_height,
        coordination_number=coordination_number(sim),
        mechanical_coordination_number=mechanical_coordination_number(sim),
        unbalanced_force_ratio=final_ratio,
        top_plate_stress=float(sim.walls.force[top, 2]) / area,
        max_preparation_stress=history.largest,
        max_plate_stress=history.largest_plate,
        preparation_stress_bound=bound,
        preparation_friction=last_friction,
        friction_lowered_during_preparation=int(last_friction < contact["friction"]),
        deposition_gravity_factor=spec["deposition_gravity_factor"] if column else 0.0,
        generation_stiffness=contact["stiffness"],
        generation_time=sim.time,
        generation_steps=sim.step,
        generation_rebuilds=sim.n_rebuilds,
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
