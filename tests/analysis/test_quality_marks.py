"""Datasets carry each run's quality; tables mark failed runs and can leave them out."""

import numpy as np
import pandas as pd
import xarray as xr

from rockshear.analysis.aggregate import gather, strain_grid, with_quality


def _run_file(path, quality):
    strain = np.linspace(0.0, 0.01, 6)
    ds = xr.Dataset(
        {
            name: ("record", np.linspace(0.0, 1.0, 6), {"units": "1", "long_name": name})
            for name in (
                "shear_stress",
                "normal_stress",
                "vertical_displacement",
                "axial_strain",
                "coordination_number",
                "unbalanced_force_ratio",
                "servo_error",
                "friction_dissipation",
                "damping_dissipation",
                "boundary_work",
                "energy_balance_error",
            )
        },
        coords={"shear_strain": ("record", strain)},
        attrs={"inertial_number": 1e-4, "steps": 10, "quality": quality},
    )
    ds.to_netcdf(path)
    return path


def test_quality_per_run_in_the_dataset_and_the_table(tmp_path):
    runs = [
        ({"gradation": "A", "normal_stress": 50.0}, _run_file(tmp_path / "a.nc", "passed")),
        (
            {"gradation": "A", "normal_stress": 100.0},
            _run_file(tmp_path / "b.nc", "failed: normal stress error sd 0.8 > 0.1"),
        ),
    ]
    ds = gather(runs, ["gradation", "normal_stress"], strain_grid(0.01, 0.002))
    assert ds["quality"].dims == ("gradation", "normal_stress")
    assert ds["quality"].sel(gradation="A", normal_stress=100.0).item().startswith("failed")
    table = pd.DataFrame({"gradation": ["A", "A"], "normal_stress_kpa": [50.0, 100.0]})
    marked = with_quality(table, ds)
    assert list(marked["quality"].str.split(":").str[0]) == ["passed", "failed"]
    kept = with_quality(table, ds, exclude_failed=True)
    assert list(kept["normal_stress_kpa"]) == [50.0]


def test_the_dataset_carries_each_runs_base_load_ratio(tiny_run_file, tmp_path):
    """The run's attribute, per run; nan for a run file written before the gate."""
    old = _run_file(tmp_path / "old.nc", "passed")
    runs = [({"replicate": 1}, tiny_run_file), ({"replicate": 2}, old)]
    ds = gather(runs, ["replicate"], strain_grid(0.01, 0.002))
    ratio = ds["base_load_ratio_at_peak"].values
    assert ratio[0] == xr.open_dataset(tiny_run_file).attrs["base_load_ratio_at_peak"]
    assert 0.9 < ratio[0] < 1.5 and np.isnan(ratio[1])
