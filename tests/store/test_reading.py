"""What a user meets when opening the files: record coordinates, compression, global
attributes of the gathered datasets and the reading API (rockshear.open_run...).

The session's tiny run (tests/tiny_campaign.py) serves all tests.
"""

import json
import subprocess
import sys
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr

import rockshear
import rockshear.store.io
from rockshear.analysis.aggregate import gather, strain_grid


def test_run_records_have_time_and_shear_strain_as_coordinates(tiny_run_file):
    with xr.open_dataset(tiny_run_file) as ds:
        assert {"time", "shear_strain"} <= set(ds.coords)
        assert ds["shear_strain"].dims == ("record",)
        assert "shear_strain" not in ds.data_vars


def test_open_run_selects_the_nearest_shear_strain(tiny_run_file):
    run = rockshear.open_run(tiny_run_file)
    strain = run["shear_strain"].values
    target = 0.5 * (strain[0] + strain[-1])
    picked = run["shear_stress"].sel(shear_strain=target, method="nearest")
    k = int(np.argmin(np.abs(strain - target)))
    assert float(picked) == run["shear_stress"].values[k]
    at_time = run["shear_stress"].sel(time=run["time"].values[k])
    assert float(at_time) == float(picked)


def test_numeric_variables_are_zlib_compressed(tiny_run_file):
    with netCDF4.Dataset(tiny_run_file) as nc:
        filters = {name: var.filters() for name, var in nc.variables.items()}
    for name in ("shear_stress", "shear_strain", "body_position", "contact_force"):
        assert filters[name]["zlib"], name


def test_snapshot_spheres_lie_at_the_bodies_and_keep_their_radii(tiny_run_file):
    run = rockshear.open_run(tiny_run_file)
    last = run.sizes["snapshot"] - 1
    spheres = rockshear.snapshot_spheres(run, strain=float(run["snapshot_shear_strain"][-1]))
    assert spheres.attrs["snapshot"] == last
    assert spheres["centre"].shape == (run.sizes["sphere"], 3)
    assert spheres["centre"].attrs["units"] == "m"
    body = run["sphere_body"].values
    distance = np.linalg.norm(
        spheres["centre"].values - run["body_position"].values[last][body], axis=1
    )
    offset = np.linalg.norm(run["sphere_offset"].values, axis=1)
    np.testing.assert_allclose(distance, offset, atol=1e-12)  # a rotation keeps lengths
    np.testing.assert_array_equal(spheres["radius"].values, run["sphere_radius"].values)


def test_snapshot_contacts_are_the_snapshots_own_and_can_drop_walls(tiny_run_file):
    run = rockshear.open_run(tiny_run_file)
    counts = run["snapshot_contact_count"].values
    contacts = rockshear.snapshot_contacts(run, snapshot=1)
    assert contacts.sizes["contact"] == counts[1]
    particles = rockshear.snapshot_contacts(run, snapshot=1, particles_only=True)
    assert (particles["contact_body2"].values >= 0).all()
    assert particles.sizes["contact"] < contacts.sizes["contact"]
    with pytest.raises(ValueError, match="exactly one"):
        rockshear.snapshot_contacts(run)


def test_gathered_dataset_carries_conventions_title_and_provenance(tiny_run_file, tmp_path):
    with xr.open_dataset(tiny_run_file) as ds:
        run_attrs = dict(ds.attrs)
    grid = strain_grid(0.02, 0.002)
    campaign = gather(
        [({"gradation": "T", "normal_stress": 50.0}, tiny_run_file)],
        ["gradation", "normal_stress"],
        grid,
    )
    calibration = gather(
        [({"stiffness": 1e6, "normal_stress": 50.0}, tiny_run_file)],
        ["stiffness", "normal_stress"],
        grid,
    )
    for ds in (campaign, calibration):
        assert ds.attrs["Conventions"] == "CF-1.8"
        assert ds.attrs["git_commit"] == run_attrs["git_commit"]
        assert ds.attrs["engine_version"] == run_attrs["engine_version"]
        assert ds.attrs["host_cpu"] == run_attrs["host_cpu"]
        assert ds.attrs["numpy_version"] == run_attrs["numpy_version"]
        assert json.loads(ds.attrs["config"]) == json.loads(run_attrs["config"])
        assert ds["normal_stress"].attrs == {"units": "kPa", "long_name": "target normal stress"}
    assert "campaign" in campaign.attrs["title"] and "calibration" in calibration.attrs["title"]
    assert calibration.attrs["gradation"] == "T" and "gradation" not in campaign.attrs
    assert campaign["gradation"].attrs["units"] == "1"
    path = tmp_path / "campaign.nc"
    rockshear.store.io.write_atomically(campaign, path)  # attributes survive the file
    assert rockshear.open_campaign(path).attrs["git_commit"] == run_attrs["git_commit"]


def test_the_reading_api_loads_no_engine():
    code = (
        "import sys, rockshear\nrockshear.open_run\n"
        "print(sorted(m for m in sys.modules if m == 'numba' or m.startswith("
        "('numba.', 'rockshear.dem', 'rockshear.protocol'))))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


def test_example_script_plots_a_run_file(tiny_run_file, tmp_path):
    script = Path(__file__).resolve().parents[2] / "examples" / "plot_run.py"
    output = tmp_path / "run.png"
    result = subprocess.run(
        [sys.executable, str(script), str(tiny_run_file), str(output)],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    assert output.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
