"""Quality gates: the verdict of a run from its servo error, energy balance and inertial
number (DirectShearTest.quality on a stand-in, no simulation)."""

from types import SimpleNamespace

import numpy as np
import xarray as xr

from rockshear.protocol.direct_shear import RECORDED, DirectShearTest
from tiny_campaign import tiny_config

GATES = tiny_config()["test"]["quality_gates"]


def _stand_in(errors, energy=1e-4, inertial=1e-4, base=(1.0, 1.02, 1.01)):
    errors = np.asarray(errors, float)
    records = np.zeros((3, len(RECORDED)))
    records[:, list(RECORDED).index("energy_balance_error")] = [0.0, -energy, energy / 2]
    records[:, list(RECORDED).index("shear_stress")] = [0.0, 3e5, 2e5]  # the peak: record 1
    records[:, list(RECORDED).index("base_load_ratio")] = base
    return SimpleNamespace(
        test={"quality_gates": GATES},
        state={
            "servo_error_sums": [len(errors), errors.sum(), (errors**2).sum()],
            "consolidation": {"consolidation_unbalanced_force_ratio": 0.001},
        },
        records=records.tolist(),
        inertial_number=inertial,
    )


def test_defaults_are_the_issues_thresholds():
    assert GATES == {
        "normal_stress_error_mean": 0.02,
        "normal_stress_error_sd": 0.10,
        "energy_balance_error": 0.01,
        "inertial_number": 1e-3,
        "base_load_ratio": 1.5,
    }


def test_a_held_stress_passes_and_records_mean_and_sd():
    q = DirectShearTest.quality(_stand_in([0.01, -0.01, 0.0, 0.02]))
    assert q["quality"] == "passed"
    assert np.isclose(q["normal_stress_error_mean"], 0.005)
    assert np.isclose(q["normal_stress_error_sd"], np.std([0.01, -0.01, 0.0, 0.02]))
    assert q["energy_balance_error_max"] == 1e-4
    assert q["base_load_ratio_at_peak"] == 1.02


def test_each_gate_beyond_its_threshold_is_named():
    q = DirectShearTest.quality(_stand_in([0.9, -0.5, 1.5], energy=0.05, inertial=0.01))
    assert q["quality"].startswith("failed: ")
    for name in ("mean", "sd", "energy balance", "inertial number"):
        assert name in q["quality"]


def test_only_the_sd_fails_when_the_mean_is_held():
    q = DirectShearTest.quality(_stand_in([0.3, -0.3, 0.3, -0.3]))
    assert q["quality"] == "failed: normal stress error sd 0.3 > 0.1"


def test_a_peak_carried_by_a_wedge_under_the_upper_box_fails():
    q = DirectShearTest.quality(_stand_in([0.0, 0.01], base=(1.0, 4.8, 1.1)))
    assert q["quality"] == "failed: base load ratio at the peak 4.8 > 1.5"
    # a wedge away from the peak does not decide the peak
    assert DirectShearTest.quality(_stand_in([0.0], base=(1.0, 1.1, 6.0)))["quality"] == "passed"


def test_a_run_without_shearing_is_failed():
    q = DirectShearTest.quality(_stand_in([]))
    assert "not measured" in q["quality"]


def test_the_run_file_carries_the_quality_attributes(tiny_run_file):
    ds = xr.open_dataset(tiny_run_file)
    for name in ("normal_stress_error_mean", "normal_stress_error_sd", "quality"):
        assert name in ds.attrs
    # the tiny box shears at 0.05 m/s: not quasi-static (inertial number 3e-3), but held
    assert "inertial number" in ds.attrs["quality"]
    assert "normal stress" not in ds.attrs["quality"]
    assert abs(ds.attrs["normal_stress_error_mean"]) < 0.02


def test_the_bottom_carries_the_plates_load_plus_the_weight(tiny_run_file):
    """Frictionless walls: the lower box's bottom carries what the top plate does, plus the
    clumps' weight, in a run without wedged clumps (force balance, a control that fails if
    a wall or a sign is wrong)."""
    ds = xr.open_dataset(tiny_run_file)
    ratio = ds["base_load_ratio"].values[1:]
    weight = 9.81 * float(ds.attrs["specimen_bulk_density"]) * 0.10 * 0.10 * 0.08
    expected = 1.0 + weight / (float(ds.attrs["normal_stress_target"]) * 0.10 * 0.10)
    assert abs(np.median(ratio) - expected) < 0.05, (np.median(ratio), expected)
    assert ds.attrs["base_load_ratio_at_peak"] < 1.5
