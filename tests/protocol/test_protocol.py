"""The laboratory procedure in software: specimen generation and the direct shear test.

A miniature apparatus keeps this fast: a 0.10 x 0.10 x 0.08 m box, parents of 18-24 mm,
soft particles (kn = 1e6 N/m, so the time step is large), short shearing. The physics and
bookkeeping checked here do not depend on the size.
"""

import json
import subprocess
import sys

import llvmlite.binding as llvm
import numba
import numpy as np
import pytest
import xarray as xr
import yaml

from rockshear.protocol.direct_shear import DirectShearTest, Interrupted, scene_from_specimen
from rockshear.runs import run_direct_shear
from rockshear.store import io
from tiny_campaign import NORMAL_STRESS_KPA, TINY, tiny_config

# --- specimen -------------------------------------------------------------------------------


def test_specimen_mass_is_dry_density_times_box_volume_within_half_a_percent(tiny_specimen_file):
    s = io.read_specimen(tiny_specimen_file)
    target = TINY["specimen"]["dry_density"] * 0.10 * 0.10 * 0.08
    assert s.mass.sum() == pytest.approx(target, rel=5e-3)
    assert s.metadata["target_mass"] == pytest.approx(target)


def test_specimen_bulk_density_is_within_3_percent_of_the_target(tiny_specimen_file):
    m = io.read_specimen(tiny_specimen_file).metadata
    assert m["bulk_density"] == pytest.approx(TINY["specimen"]["dry_density"], rel=0.03)
    # porosity from the same volume: n = 1 - rho_bulk / rho_solid
    assert m["porosity"] == pytest.approx(1.0 - m["bulk_density"] / 2650.0, rel=1e-2)


def test_specimen_metadata_records_friction_seed_templates_and_size_warning(tiny_specimen_file):
    m = io.read_specimen(tiny_specimen_file).metadata
    assert m["seed"] == 1 and m["gradation"] == "T"
    assert m["preparation_method"] == "radius_expansion" and m["preparation_friction"] == 0.0
    counts = [m[f"template_count_{n}"] for n in ("elongated", "flat", "angular", "bent")]
    assert sum(counts) == m["particle_count"] and min(counts) > 0
    assert "box size / d_max" in m["warnings"]  # 0.10 / 0.024 < 7
    assert m["coordination_number"] > 3.0  # a packing in contact, not a loose heap


def test_specimen_clumps_do_not_overlap_beyond_contact_tolerance(tiny_specimen_file):
    s = io.read_specimen(tiny_specimen_file)
    scene, _, _ = scene_from_specimen(s, tiny_config(), 1.0e6, wall_height=0.2)
    _, spheres, _ = scene.build()
    from rockshear.dem.engine import Simulation

    sim = Simulation(scene)  # places member spheres
    x, r, body = sim.spheres.position, sim.spheres.radius, sim.spheres.body
    gap = np.linalg.norm(x[:, None] - x[None, :], axis=2) - r[:, None] - r[None, :]
    other = body[:, None] != body[None, :]
    overlap_ratio = -gap[other] / np.minimum(r[:, None], r[None, :])[other]
    # contact overlaps under the compaction load only: far below 1 % of a radius
    assert overlap_ratio.max() < 0.01
    assert spheres.radius.shape == r.shape


def test_specimen_file_rebuilds_the_same_clumps(tiny_specimen_file):
    s = io.read_specimen(tiny_specimen_file)
    scene, _, _ = scene_from_specimen(s, tiny_config(), 1.0e6, wall_height=0.2)
    bodies, _, _ = scene.build()
    np.testing.assert_allclose(bodies.mass, s.mass, rtol=1e-12)
    np.testing.assert_allclose(bodies.position, s.position, rtol=0, atol=0)


# --- direct shear ---------------------------------------------------------------------------


def test_servo_holds_the_normal_stress_during_shearing(tiny_run_file):
    ds = xr.open_dataset(tiny_run_file)
    sigma = ds["normal_stress"].values[1:]  # after the first record at the start of shearing
    target = NORMAL_STRESS_KPA * 1e3
    assert abs(sigma.mean() - target) < 0.02 * target
    assert sigma.std() < 0.10 * target


def test_energy_balance_of_the_shear_run_closes_within_1_percent(tiny_run_file):
    ds = xr.open_dataset(tiny_run_file)
    assert np.abs(ds["energy_balance_error"].values).max() < 0.01
    assert ds["boundary_work"].values[-1] > 0.0  # the box does work on the specimen
    assert ds["friction_dissipation"].values[-1] > 0.0


def test_run_file_has_cf_units_long_names_and_provenance(tiny_run_file):
    ds = xr.open_dataset(tiny_run_file)
    for name in ("shear_strain", "shear_stress", "normal_stress", "vertical_displacement"):
        assert ds[name].dims == ("record",)
    for name, var in ds.data_vars.items():
        assert "units" in var.attrs and "long_name" in var.attrs, name
    assert ds["shear_stress"].attrs["units"] == "Pa"
    for key in ("git_commit", "rockshear_version", "engine_version", "config", "inertial_number"):
        assert key in ds.attrs
    assert ds.attrs["host_cpu"] == llvm.get_host_cpu_name()  # where the bits were made
    assert ds.attrs["numba_version"] == numba.__version__
    assert set(json.loads(ds.attrs["config"])["box"]) >= {"length", "width", "height"}
    assert ds["shear_strain"].values[-1] == pytest.approx(0.06, abs=0.002)


def test_snapshots_hold_poses_displacements_and_contact_forces(tiny_run_file):
    ds = xr.open_dataset(tiny_run_file)
    np.testing.assert_allclose(ds["snapshot_strain"].values, [0.0, 0.015, 0.02, 0.06])
    assert ds["snapshot_contact_count"].values.sum() == ds.sizes["contact"]
    assert np.all(ds["contact_normal_force"].values > 0.0)
    np.testing.assert_allclose(np.linalg.norm(ds["contact_normal"].values, axis=1), 1.0)
    first = ds["body_displacement"].isel(snapshot=0).values
    assert np.abs(first).max() < 1e-3  # snapshot at shear strain 0: nothing has moved yet
    assert set(np.unique(ds["layer"].values)) == set(range(6))  # six bands, all populated


def test_shear_stress_and_strain_follow_eqs_3_and_4_from_wall_forces(tiny_specimen_file):
    """Check the recorded measures against the wall forces and positions by hand."""
    config = tiny_config()
    test = DirectShearTest(io.read_specimen(tiny_specimen_file), config, 50e3, 1.0e6)

    class Quiet:
        def update(self, *args):
            pass

    test.consolidate(Quiet())
    test.sim.run(2000)  # shear a little (at the first velocity of the start-up ramp)
    walls = test.sim.walls
    delta = walls.centre[test.walls["upper_front"], 1] - test.state["shear_start_y"]
    elapsed = test.sim.time - test.state["shear_start_time"]
    velocity = walls.velocity[test.walls["upper_front"], 1]
    assert 0.0 < velocity <= 0.05
    assert delta == pytest.approx(velocity * elapsed, rel=1e-9)  # delta = v t
    L, B = 0.10, 0.10
    upper = ["upper_front", "upper_back", "upper_left", "upper_right", "upper_wing"]
    tau = -sum(walls.force[test.walls[n], 1] for n in upper) / (L * (B - delta))
    sigma = walls.force[test.walls["top_plate"], 2] / (L * (B - delta))
    assert test.measured_shear_stress() == pytest.approx(tau, rel=1e-12)
    assert test.measured_normal_stress() == pytest.approx(sigma, rel=1e-12)
    assert test.shear_displacement / B == pytest.approx(delta / B)  # eq. 4


@pytest.mark.slow  # a checkpoint per call into numba and a second run
def test_resumed_run_equals_an_uninterrupted_run(tiny_specimen_file, tiny_run_file, tmp_path):
    # a checkpoint before every call into numba (one per record or snapshot), interrupted
    # after 8 of them: mid-run, past the start-up ramp
    config = tiny_config(checkpoint_minutes=1e-9)
    output = tmp_path / "resumed.nc"
    with pytest.raises(Interrupted):
        run_direct_shear(
            config,
            tiny_specimen_file,
            NORMAL_STRESS_KPA,
            1.0e6,
            output,
            interrupt_after_checkpoints=8,
        )
    assert not output.exists()  # an interrupted run leaves no result behind
    assert output.with_name(output.name + ".checkpoint.npz").exists()
    run_direct_shear(config, tiny_specimen_file, NORMAL_STRESS_KPA, 1.0e6, output, resume=True)
    a, b = xr.open_dataset(tiny_run_file), xr.open_dataset(output)
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert a.attrs["steps"] == b.attrs["steps"]
    assert not output.with_name(output.name + ".checkpoint.npz").exists()


# --- bad input --------------------------------------------------------------------------------


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "rockshear.cli", *args], capture_output=True, text=True
    )


@pytest.fixture()
def config_file(tmp_path):
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(TINY))
    return path


def test_unknown_gradation_is_refused_naming_the_option(config_file, tmp_path):
    out = _cli(
        "specimen", "--config", str(config_file), "--gradation", "Z", "-o", str(tmp_path / "s.nc")
    )
    assert out.returncode != 0
    assert "--gradation" in out.stderr and "'T'" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_negative_normal_stress_is_refused_naming_the_option(tiny_specimen_file, tmp_path):
    out = _cli(
        "shear", str(tiny_specimen_file), "--normal-stress-kpa", "-5", "-o", str(tmp_path / "r.nc")
    )
    assert out.returncode != 0 and "--normal-stress-kpa" in out.stderr


def test_strain_beyond_the_wing_plates_is_refused_naming_the_key(tmp_path):
    config = yaml.safe_load(yaml.safe_dump(TINY))
    config["test"]["max_shear_strain"] = 0.2  # 20 mm of travel, wings of 12 mm
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(config))
    out = _cli("specimen", "--config", str(path), "--gradation", "T", "-o", str(tmp_path / "s.nc"))
    assert out.returncode != 0
    assert "test.max_shear_strain" in out.stderr and "wing_length" in out.stderr


def test_missing_specimen_file_is_refused_naming_it(config_file, tmp_path):
    missing = tmp_path / "nope.nc"
    out = _cli(
        "shear",
        str(missing),
        "--config",
        str(config_file),
        "--normal-stress-kpa",
        "50",
        "-o",
        str(tmp_path / "r.nc"),
    )
    assert out.returncode != 0 and "SPECIMEN" in out.stderr and "nope.nc" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_snapshots_carry_clump_velocities_the_upper_half_moving_with_the_upper_box(tiny_run_file):
    ds = xr.open_dataset(tiny_run_file)
    assert ds["body_velocity"].attrs["units"] == "m/s"
    last = ds.sizes["snapshot"] - 1
    z = ds["body_position"].values[last, :, 2]
    vy = ds["body_velocity"].values[last, :, 1]
    plane = 0.5 * TINY["specimen"]["box"]["height"]
    v = TINY["test"]["shear_velocity"]
    assert vy[z > plane + 0.01].mean() > vy[z < plane - 0.01].mean() + 0.2 * v
