"""Specimen preparation with a bounded stress history (the miniature box of tiny_campaign).

Each method must reach the target porosity at the box height without any wall or plate
stress above ``specimen.preparation_stress_kpa``; and the stress history must matter: a
normally consolidated specimen contracts more under sigma_n than the same specimen preloaded
to many times sigma_n and unloaded.
"""

import numpy as np
import pytest

from rockshear.protocol import specimen as specimen_module
from rockshear.protocol.direct_shear import RECORDED, DirectShearTest
from rockshear.protocol.specimen import METHODS, generate_specimen
from tiny_campaign import tiny_config


@pytest.fixture(scope="module", params=METHODS)
def prepared(request):
    config = tiny_config()
    config["specimen"]["method"] = request.param
    return config, generate_specimen(config, "T", 2)


@pytest.mark.slow
def test_no_wall_or_plate_stress_exceeds_the_preparation_bound(prepared):
    config, specimen = prepared
    m = specimen.metadata
    bound = 1e3 * config["specimen"]["preparation_stress_kpa"]
    assert m["preparation_stress_bound"] == bound
    assert 0.0 < m["max_preparation_stress"] <= bound
    assert m["max_plate_stress"] <= m["max_preparation_stress"]


@pytest.mark.slow
def test_each_method_meets_the_target_porosity_within_the_tolerance(prepared):
    config, specimen = prepared
    m = specimen.metadata
    target = 1.0 - config["specimen"]["dry_density"] / config["specimen"]["solid_density"]
    assert m["target_porosity"] == pytest.approx(target)
    assert abs(m["porosity"] - target) <= config["specimen"]["porosity_tolerance"]
    assert "misses the target" not in m["warnings"]
    assert m["unbalanced_force_ratio"] < config["specimen"]["settle_unbalanced_force_ratio"]


@pytest.mark.slow
def test_friction_reduction_lowers_the_friction_and_records_it():
    config = tiny_config()
    config["specimen"]["method"] = "friction_reduction"
    config["specimen"]["preparation_stress_kpa"] = 5.0
    m = generate_specimen(config, "T", 3).metadata
    assert m["preparation_friction"] < config["contact"]["friction"]
    assert m["friction_lowered_during_preparation"] == 1
    assert m["max_preparation_stress"] <= 5e3


@pytest.mark.slow
def test_radius_expansion_that_jams_at_full_friction_lowers_it_to_reach_the_target():
    config = tiny_config()
    config["specimen"]["growth_friction"] = 0.6
    m = generate_specimen(config, "T", 3).metadata
    assert m["preparation_friction"] < 0.6 and m["friction_lowered_during_preparation"] == 1
    assert abs(m["porosity_error"]) <= config["specimen"]["porosity_tolerance"]


@pytest.mark.slow
def test_a_frictionless_jam_lets_the_plate_yield_and_records_the_miss_of_the_target(
    monkeypatch,
):
    """Parents of 22-28 mm in the 0.10 m box jam frictionless under 12.5 kPa before they
    reach their size: the plate yields within the bound, and the specimen says by how much
    it is looser than the target (0.003 here: within the default tolerance of 0.005).

    The yielding plate moves no faster than the clumps grow: at the compaction velocity it
    came back onto the specimen after every lift-off, and its stress, averaging the growth's
    aim, stalled the growth (C seed 4 of the study's config)."""
    config = tiny_config()
    config["gradations"]["T"] = {"d_min": 0.022, "d_max": 0.028}
    config["specimen"]["preparation_stress_kpa"] = 25.0
    config["specimen"]["porosity_tolerance"] = 1e-4  # any miss is reported
    plate_speeds = []
    step = specimen_module.PlateServo.step

    def recorded_step(servo, target, stress):
        step(servo, target, stress)
        plate_speeds.append(abs(float(servo.sim.walls.velocity[servo.top, 2])))

    monkeypatch.setattr(specimen_module.PlateServo, "step", recorded_step)
    m = generate_specimen(config, "T", 1).metadata
    assert plate_speeds and max(plate_speeds) <= config["specimen"]["growth_speed"] * (1 + 1e-12)
    assert m["porosity_error"] > 1e-4  # looser than the target: the plate rose
    assert (
        f"misses the target {m['target_porosity']:.4f} by {m['porosity_error']:+.4f}"
        in (m["warnings"])
    )
    assert m["max_preparation_stress"] <= 25e3


@pytest.mark.slow
def test_the_plate_presses_a_deposit_no_faster_than_the_growth_speed(monkeypatch):
    """A deposit is pressed from its surface to the box height at growth_speed at most: at
    the compaction velocity (0.2 m/s) the plate loaded the jamming skeleton faster than its
    servo followed, and the full box's C seed 1 reached 68 kPa against the 50 kPa bound."""
    config = tiny_config()
    config["specimen"]["method"] = "deposit"
    pressing, plate_speeds = [], []
    press, step = specimen_module._press, specimen_module.PlateServo.step

    def recorded_press(*args):
        pressing.append(True)
        press(*args)
        pressing.clear()

    def recorded_step(servo, target, stress):
        step(servo, target, stress)
        if pressing:
            plate_speeds.append(abs(float(servo.sim.walls.velocity[servo.top, 2])))

    monkeypatch.setattr(specimen_module, "_press", recorded_press)
    monkeypatch.setattr(specimen_module.PlateServo, "step", recorded_step)
    m = generate_specimen(config, "T", 3).metadata
    assert m["deposit_height"] > config["specimen"]["box"]["height"] + 0.005  # pressed 5+ mm
    assert len(plate_speeds) > 100
    assert max(plate_speeds) <= config["specimen"]["growth_speed"] * (1 + 1e-12)
    assert m["max_preparation_stress"] <= 1e3 * config["specimen"]["preparation_stress_kpa"]
    assert abs(m["porosity_error"]) <= config["specimen"]["porosity_tolerance"]


@pytest.mark.slow
def test_a_plate_left_above_the_specimen_settles_onto_it_within_the_bound(monkeypatch):
    """After preparation the plate may stand above the specimen (a yield, or the packing
    sinking under gravity). The settling plate must come down onto it without an impact
    above the bound: at the compaction velocity (0.2 m/s) this one reaches 36 kPa against
    10 kPa. The plate is lifted 0.5 mm after growth and settling runs for 0.1 s, long
    enough to land at the settling speed."""
    config = tiny_config()
    config["specimen"]["preparation_stress_kpa"] = 10.0
    grow, settle = specimen_module._grow, specimen_module._settle
    landed = []

    def grow_then_lift(sim, history, servo, box, spec, bound, say):
        friction = grow(sim, history, servo, box, spec, bound, say)
        plate = sim.walls.centre[servo.top].copy()
        sim.place_wall(servo.top, plate + (0.0, 0.0, 5e-4))
        return friction

    def settle_for_a_while(sim, history, servo, holding_stress, ratio, max_time):
        final = settle(sim, history, servo, holding_stress, 0.0, 0.1)
        landed.append(history.sample()[1])
        return final

    monkeypatch.setattr(specimen_module, "_grow", grow_then_lift)
    monkeypatch.setattr(specimen_module, "_settle", settle_for_a_while)
    m = generate_specimen(config, "T", 2).metadata
    assert landed[0] > 0.0  # the plate reached the specimen
    assert m["max_preparation_stress"] <= 10e3


class _Quiet:
    def update(self, *args):
        pass


def _hold(test, normal_stress, duration):
    """Servo the plate to ``normal_stress`` (Pa) for ``duration`` s before the test proper."""
    test.normal_stress = normal_stress
    for _ in range(int(duration / (test._chunk() * test.sim.dt))):
        test._servo(integrate=False)
        test.sim.run(test._chunk())


def _largest_compression(test, normal_stress):
    """Consolidate at ``normal_stress`` and shear; the largest settlement of the plate (m)."""
    test.normal_stress = normal_stress
    test.consolidate(_Quiet())
    test.shear(_Quiet())
    dz = np.array(test.records)[:, list(RECORDED).index("vertical_displacement")]
    return -dz.min()


@pytest.mark.slow
def test_normally_consolidated_specimen_compresses_more_than_a_preloaded_one():
    """The same specimen sheared at sigma_n: first loaded from its preparation stress, and
    after a preload to 20 x sigma_n and unloading (overconsolidation ratio 20). The preload
    locks a denser, interlocked structure in, which dilates at once."""
    config = tiny_config()
    sigma = 25e3
    specimen = generate_specimen(config, "T", 4)
    stiffness = config["contact"]["stiffness"]
    normal = _largest_compression(DirectShearTest(specimen, config, sigma, stiffness), sigma)
    preloaded = DirectShearTest(specimen, config, sigma, stiffness)
    _hold(preloaded, 20 * sigma, 0.3)
    overconsolidated = _largest_compression(preloaded, sigma)
    assert normal > overconsolidated + 1e-5, (normal, overconsolidated)


@pytest.mark.slow
def test_the_target_porosity_lies_between_the_loosest_and_the_densest_packing():
    """n_max (a deposit at full friction under 10 kPa) > target > n_min (frictionless at
    200 kPa): otherwise the target could not be prepared at all with these clumps."""
    from rockshear.pipeline.config import validate
    from rockshear.pipeline.stages import config_from_specimen_slice, limit_specimen_slice

    base = tiny_config()
    porosity = {}
    for limit in ("loosest", "densest"):
        part = limit_specimen_slice(base, limit, "T")
        config = validate(config_from_specimen_slice(part), check_consistency=False)
        porosity[limit] = generate_specimen(config, "T", 5).metadata["porosity"]
    target = 1.0 - base["specimen"]["dry_density"] / base["specimen"]["solid_density"]
    assert porosity["densest"] < target < porosity["loosest"], porosity
