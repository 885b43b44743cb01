"""Porosity limits: the shear-zone porosity of a snapshot, relative density, state parameter."""

import json

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from rockshear.analysis.limits import limits_table, shear_zone_porosity, void_ratio

BOX = {"length": 0.3, "width": 0.3, "height": 0.2, "wing_length": 0.06}


def run_with_bodies(z, diameter, delta):
    n = len(z)
    position = np.zeros((1, n, 3))
    position[0, :, 2] = z
    return xr.Dataset(
        {
            "body_position": (("snapshot", "body", "xyz"), position),
            "parent_diameter": (("body",), np.full(n, diameter)),
            "snapshot_time": (("snapshot",), [1.0]),
            "time": (("record",), [0.0, 2.0]),
            "shear_displacement": (("record",), [0.0, 2.0 * delta]),
        },
        attrs={"config": json.dumps({"box": BOX})},
    )


def test_shear_zone_porosity_counts_the_clumps_centred_in_the_band_over_the_overlap():
    d, delta = 0.03, 0.03
    inside = np.full(40, 0.1)  # on the shear plane
    outside = np.array([0.1 + 2.0 * d, 0.1 - 2.0 * d])  # beyond the 3-diameter band
    run = run_with_bodies(np.concatenate([inside, outside]), d, delta)
    solid = 40 * np.pi / 6 * d**3
    expected = 1.0 - solid / (0.3 * (0.3 - delta) * 3 * d)
    assert shear_zone_porosity(run, 3.0) == pytest.approx(expected, rel=1e-12)


def test_relative_density_and_state_parameter_from_void_ratios(tmp_path):
    specimens = []
    for limit, n in (("loosest", 0.50), ("densest", 0.40)):
        path = tmp_path / f"{limit}.nc"
        xr.Dataset(attrs={"porosity": n}).to_netcdf(path)
        specimens.append(({"limit": limit, "gradation": "C", "replicate": 1}, path))
    table = limits_table(specimens, [], 0.434, 3.0).set_index("gradation")
    e, e_max, e_min = void_ratio(0.434), void_ratio(0.5), void_ratio(0.4)
    assert table.loc["C", "relative_density"] == pytest.approx((e_max - e) / (e_max - e_min))
    assert isinstance(table, pd.DataFrame) and "state_parameter" not in table
