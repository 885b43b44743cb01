"""The box velocity held within the quasi-static regime (protocol/shear_rate.py): the
inertial number against its definition, the cap, and a run that shears at the capped
velocity."""

import math

import numpy as np
import pytest
import xarray as xr

from rockshear.pipeline import resources
from rockshear.pipeline.config import validate
from rockshear.protocol.shear_rate import inertial_number, run_shear_velocity
from rockshear.runs import run_direct_shear
from tiny_campaign import NORMAL_STRESS_KPA, tiny_config

# the study's box (0.20 m high) and gradation C (mean parent 0.05 m), granite
H, D_C, RHO = 0.20, 0.05, 2650.0


def test_inertial_number_of_gradation_c_at_the_default_velocity():
    # I = (v / H) d sqrt(rho / sigma) = 0.125 1/s x 0.05 m x sqrt(2650 / 5e4)
    expected = 0.125 * 0.05 * math.sqrt(2650.0 / 5.0e4)
    assert inertial_number(0.025, H, D_C, RHO, 50e3) == pytest.approx(expected, rel=1e-12)
    assert expected == pytest.approx(1.439e-3, rel=1e-3)
    # I ~ 1 / sqrt(sigma): four times the stress halves it
    assert inertial_number(0.025, H, D_C, RHO, 200e3) == pytest.approx(0.5 * expected)


def test_the_cap_slows_only_the_runs_that_would_exceed_it():
    test = {"shear_velocity": 0.025, "max_inertial_number": 1e-3}
    # C at 50 kPa: I = 1.44e-3 at 0.025 m/s, so it shears at 0.025 / 1.44
    capped = run_shear_velocity(test, H, D_C, RHO, 50e3)
    assert capped == pytest.approx(0.025 * 1e-3 / 1.439e-3, rel=1e-3)
    assert inertial_number(capped, H, D_C, RHO, 50e3) <= 1e-3
    assert inertial_number(capped, H, D_C, RHO, 50e3) == pytest.approx(1e-3, rel=1e-14)
    # C at 200 kPa (I = 7.2e-4) and gradation A (mean 0.03 m) at 50 kPa (8.6e-4): unchanged
    assert run_shear_velocity(test, H, D_C, RHO, 200e3) == 0.025
    assert run_shear_velocity(test, H, 0.03, RHO, 50e3) == 0.025
    # null: every run at shear_velocity
    assert run_shear_velocity({**test, "max_inertial_number": None}, H, D_C, RHO, 50e3) == 0.025


@pytest.mark.parametrize("sigma", np.geomspace(1e3, 1e6, 25))
def test_the_capped_velocity_never_rounds_above_the_cap(sigma):
    test = {"shear_velocity": 10.0, "max_inertial_number": 1e-3}
    v = run_shear_velocity(test, H, D_C, RHO, sigma)
    assert inertial_number(v, H, D_C, RHO, sigma) <= 1e-3
    assert inertial_number(math.nextafter(v, 1.0), H, D_C, RHO, sigma) > 1e-3 * (1 - 1e-15)


def test_job_estimates_use_the_run_velocity():
    config = validate({})
    # C at 50 kPa shears 1.44 times slower than at 200 kPa, where the cap does not apply
    slow = resources.shear_velocity(config, "C", 50)
    assert resources.shear_velocity(config, "C", 200) == 0.025
    assert slow == pytest.approx(0.025 / 1.439, rel=5e-3)
    uncapped = validate({"test": {"max_inertial_number": None}})
    assert resources.shear_velocity(uncapped, "C", 50) == 0.025


def test_a_capped_run_shears_at_the_capped_velocity_and_passes_the_gate(
    tiny_specimen_file, tmp_path
):
    # the miniature box shears at 0.05 m/s with I = 3.0e-3; capped at the quality gate's
    # 1e-3 it must move at about a third of that speed, and the run file must say so
    config = tiny_config(max_shear_strain=0.012, snapshot_strains=[], max_inertial_number=1e-3)
    path = tmp_path / "capped.nc"
    run_direct_shear(config, tiny_specimen_file, NORMAL_STRESS_KPA, 1.0e6, path)
    ds = xr.open_dataset(path)
    v = ds.attrs["shear_velocity"]
    assert v == pytest.approx(0.05 * 1e-3 / 3.0e-3, rel=0.05)
    assert ds.attrs["shear_velocity_units"] == "m/s"
    assert ds.attrs["inertial_number"] <= 1e-3
    assert ds.attrs["inertial_number"] == pytest.approx(1e-3, rel=1e-12)
    # the box's travel over time after its ramp: the recorded velocity, not the config's
    t, travel = ds["time"].values, ds["shear_displacement"].values
    late = t > 0.5 * t[-1]
    slope = np.polyfit(t[late], travel[late], 1)[0]
    assert slope == pytest.approx(v, rel=1e-6)
    assert "inertial number" not in ds.attrs["quality"]


def test_a_cap_that_does_not_bind_changes_no_bit(tiny_specimen_file, tmp_path):
    # I = 3.0e-3 in the miniature box: a cap of 1e-2 leaves the run as without one
    runs = {}
    for name, cap in (("none", None), ("loose", 1e-2)):
        config = tiny_config(max_shear_strain=0.006, snapshot_strains=[], max_inertial_number=cap)
        run_direct_shear(config, tiny_specimen_file, NORMAL_STRESS_KPA, 1.0e6, tmp_path / name)
        runs[name] = xr.open_dataset(tmp_path / name)
    assert runs["loose"].attrs["shear_velocity"] == 0.05
    for name in ("shear_stress", "normal_stress", "vertical_displacement"):
        np.testing.assert_array_equal(runs["none"][name].values, runs["loose"][name].values)
