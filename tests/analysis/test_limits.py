"""Porosity limits: the shear-zone porosity of a snapshot, relative density, state parameter."""

import json

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from rockshear.analysis.limits import limits_table, shear_zone_porosity, void_ratio

BOX = {"length": 0.3, "width": 0.3, "height": 0.2, "wing_length": 0.06}


def run_with_bodies(z, diameter, delta, y=None):
    n = len(z)
    position = np.zeros((1, n, 3))
    position[0, :, 1] = 0.15 if y is None else y
    position[0, :, 2] = z
    quaternion = np.zeros((1, n, 4))
    quaternion[..., 0] = 1.0
    return xr.Dataset(
        {
            "body_position": (("snapshot", "body", "xyz"), position),
            "body_quaternion": (("snapshot", "body", "quaternion"), quaternion),
            "sphere_body": (("sphere",), np.arange(n)),
            "sphere_offset": (("sphere", "xyz"), np.zeros((n, 3))),
            "sphere_radius": (("sphere",), np.full(n, 0.5 * diameter)),
            "parent_diameter": (("body",), np.full(n, diameter)),
            "snapshot_time": (("snapshot",), [1.0]),
            "time": (("record",), [0.0, 2.0]),
            "shear_displacement": (("record",), [0.0, 2.0 * delta]),
        },
        attrs={"config": json.dumps({"box": BOX})},
    )


def test_shear_zone_porosity_counts_the_solid_inside_the_band_over_the_overlap():
    d, delta = 0.03, 0.03
    inside = np.full(40, 0.1)  # on the shear plane
    outside = np.array([0.1 + 2.0 * d, 0.1 - 2.0 * d, 0.1, 0.1])  # beyond the band ...
    y = np.concatenate([np.full(42, 0.15), [0.01, 0.31]])  # ... or beyond the overlap
    run = run_with_bodies(np.concatenate([inside, outside]), d, delta, y)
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


def test_a_sphere_centred_on_the_band_face_counts_half():
    d = 0.03
    run = run_with_bodies(np.array([0.1 + 1.5 * d]), d, 0.0)  # on the upper face of the band
    expected = 1.0 - 0.5 * np.pi / 6 * d**3 / (0.3 * 0.3 * 3 * d)
    assert shear_zone_porosity(run, 3.0) == pytest.approx(expected, rel=1e-12)


def test_slab_volume_of_a_sphere_is_its_caps():
    from rockshear.analysis.limits import sphere_volume_in_slab

    r = 0.01
    whole = sphere_volume_in_slab(np.array([0.0]), r, -1.0, 1.0)[0]
    assert whole == pytest.approx(4 / 3 * np.pi * r**3)
    cap = sphere_volume_in_slab(np.array([0.0]), r, 0.5 * r, 1.0)[0]  # height r / 2
    assert cap == pytest.approx(np.pi * (0.5 * r) ** 2 * (3 * r - 0.5 * r) / 3)


def test_the_limits_carry_their_seed_to_seed_spread(tmp_path):
    specimens = []
    for limit, porosities in (("loosest", (0.50, 0.52, 0.54)), ("densest", (0.40,))):
        for seed, n in enumerate(porosities, start=1):
            path = tmp_path / f"{limit}{seed}.nc"
            xr.Dataset(attrs={"porosity": n}).to_netcdf(path)
            specimens.append(({"limit": limit, "gradation": "A", "replicate": seed}, path))
    row = limits_table(specimens, [], 0.434, 3.0).set_index("gradation").loc["A"]
    assert row["n_max"] == pytest.approx(0.52)
    assert row["n_max_sd"] == pytest.approx(0.02)
    assert row["n_max_files"] == 3 and row["n_min_files"] == 1
    assert np.isnan(row["n_min_sd"])


def two_snapshot_run(z_start, z_end, d):
    """Bodies at heights ``z_start`` in the first snapshot and ``z_end`` in the last."""
    first = run_with_bodies(z_start, d, 0.0)
    position = np.concatenate(
        [first["body_position"].values, run_with_bodies(z_end, d, 0.0)["body_position"].values]
    )
    return first.assign(
        body_position=(("snapshot", "body", "xyz"), position),
        body_quaternion=(
            ("snapshot", "body", "quaternion"),
            np.repeat(first["body_quaternion"].values, 2, axis=0),
        ),
        snapshot_time=(("snapshot",), [0.0, 1.0]),
    )


def test_the_shear_zone_state_compares_the_band_at_the_start_with_it_at_the_end(tmp_path):
    d = 0.03
    # 40 bodies in the band at the start; 10 of them leave it by the end (the band dilates)
    start = np.full(40, 0.1)
    end = np.concatenate([np.full(30, 0.1), np.full(10, 0.1 + 3.0 * d)])
    path = tmp_path / "run.nc"
    two_snapshot_run(start, end, d).to_netcdf(path)
    runs = [({"gradation": "C", "replicate": 1}, path)]
    row = limits_table([], runs, 0.434, 3.0).set_index("gradation").loc["C"]
    band = 0.3 * 0.3 * 3 * d
    n0 = 1.0 - 40 * np.pi / 6 * d**3 / band
    n_cs = 1.0 - 30 * np.pi / 6 * d**3 / band
    assert row["n_shear_zone_start"] == pytest.approx(n0, rel=1e-12)
    assert row["n_cs"] == pytest.approx(n_cs, rel=1e-12)
    assert row["state_parameter_shear_zone"] == pytest.approx(void_ratio(n0) - void_ratio(n_cs))
    assert row["state_parameter_shear_zone"] < 0  # denser than critical: dilates
    assert row["state_parameter"] == pytest.approx(void_ratio(0.434) - void_ratio(n_cs))
