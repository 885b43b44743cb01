"""The specimen and run files' writer (rockshear.store.netcdf) against xarray's own: the same
file layout, read back by xarray as the same Dataset, and a simulation's process that loads
neither xarray nor pandas."""

import json
import subprocess
import sys
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr

from rockshear.store import io, netcdf

TESTS = Path(__file__).resolve().parents[1]


def _example():
    """Every kind of content the specimen and run files hold: floats with NaN, integers,
    names, a dimension coordinate, labels of the records and of the snapshots, a label no
    variable shares (listed globally), and number and string attributes."""
    records = np.linspace(0.0, 1.0, 5)
    variables = {
        "time": io.variable(("record",), records * 2, "s", "time"),
        "shear_stress": io.variable(("record",), [1.0, np.nan, 3.0, 4.0, 5.0], "Pa", "stress"),
        "shear_strain": io.variable(("record",), records, "1", "strain"),
        "count": io.variable(("snapshot",), [3, 4], "1", "contacts", sample_dimension="contact"),
        "position": io.variable(
            ("snapshot", "body", "xyz"), np.arange(12.0).reshape(2, 2, 3), "m", "centroid"
        ),
        "template": io.variable(("body",), np.array([0, 1], dtype=np.int64), "1", "template"),
        "xyz": io.labels("xyz", "xyz"),
        "template_name": io.labels("template", ["cube", "rod", "flake"]),
        "snapshot_strain": io.variable(("snapshot",), [0.05, 0.1], "1", "requested strain"),
    }
    coordinates = ("time", "shear_strain", "xyz", "template_name", "snapshot_strain")
    attrs = {"title": "example", "steps": 1200, "time_step": 2.5e-6, "config": json.dumps({})}
    return netcdf.Fields(variables, coordinates, attrs)


def _as_xarray(fields):
    """The Dataset xarray would have written for the same content."""
    variables = {
        name: xr.Variable(var.dims, var.data, var.attrs) for name, var in fields.variables.items()
    }
    return xr.Dataset(variables, attrs=fields.attrs).set_coords(list(fields.coordinates))


def _layout(path):
    """What a netCDF reader sees: dimensions, each variable's type, dimensions, attributes
    (in order), filters and chunking, and the global attributes (in order)."""
    with netCDF4.Dataset(path) as nc:
        variables = {
            name: (
                str(v.dtype),
                v.dimensions,
                [(k, repr(v.getncattr(k))) for k in v.ncattrs()],
                v.filters(),
                v.chunking(),
            )
            for name, v in nc.variables.items()
        }
        attrs = [(k, repr(nc.getncattr(k))) for k in nc.ncattrs()]
        return {k: len(d) for k, d in nc.dimensions.items()}, variables, attrs


def _both_writers(fields, folder):
    ours, theirs = folder / "ours.nc", folder / "theirs.nc"
    netcdf.write(fields, ours)
    dataset = _as_xarray(fields)
    dataset.to_netcdf(theirs, encoding=io.compression(dataset))
    return ours, theirs


@pytest.mark.parametrize("source", ["example", "specimen", "run"])
def test_the_layout_is_that_of_xarray(source, tiny_specimen_file, tiny_run_file, tmp_path):
    fields = {
        "example": _example,
        "specimen": lambda: netcdf.read(tiny_specimen_file),
        "run": lambda: netcdf.read(tiny_run_file),
    }[source]()
    ours, theirs = _both_writers(fields, tmp_path)
    assert _layout(ours) == _layout(theirs)
    with xr.open_dataset(ours) as a, xr.open_dataset(theirs) as b:
        xr.testing.assert_identical(a.load(), b.load())


def test_a_file_reads_back_as_written(tmp_path):
    fields = _example()
    netcdf.write(fields, tmp_path / "f.nc")
    back = netcdf.read(tmp_path / "f.nc")
    assert list(back.variables) == list(fields.variables)
    assert set(back.coordinates) == set(fields.coordinates)
    assert back.attrs == fields.attrs
    for name, var in fields.variables.items():
        got = back[name]
        assert got.dims == var.dims and got.attrs == var.attrs, name
        assert got.data.dtype.kind == var.data.dtype.kind, name
        np.testing.assert_array_equal(got.data, var.data)


def test_the_records_are_labelled_by_time_and_strain_and_the_names_globally(tmp_path):
    netcdf.write(_example(), tmp_path / "f.nc")
    with netCDF4.Dataset(tmp_path / "f.nc") as nc:
        assert nc["shear_stress"].getncattr("coordinates") == "shear_strain time"
        assert nc["position"].getncattr("coordinates") == "snapshot_strain"
        assert "coordinates" not in nc["template"].ncattrs()
        assert nc.getncattr("coordinates") == "template_name"
        assert np.isnan(nc["shear_stress"].getncattr("_FillValue"))
        assert "_FillValue" not in nc["template"].ncattrs()


def test_a_dimension_with_two_lengths_is_refused(tmp_path):
    fields = _example()
    fields.variables["template"] = io.variable(("body",), [0, 1, 2], "1", "template")
    with pytest.raises(ValueError, match="body"):
        netcdf.write(fields, tmp_path / "f.nc")


def test_values_it_cannot_encode_are_refused(tmp_path):
    fields = _example()
    fields.variables["touching"] = io.variable(("body",), [True, False], "1", "touching")
    with pytest.raises(TypeError, match="touching"):
        netcdf.write(fields, tmp_path / "f.nc")


def test_a_variable_needs_one_dimension_per_axis():
    with pytest.raises(ValueError, match="dimensions"):
        netcdf.Variable(("body",), np.zeros((2, 3)))


RUN_ALONE = """
import sys
sys.path.insert(0, sys.argv[1])
from tiny_campaign import NORMAL_STRESS_KPA, tiny_config
from rockshear.runs import run_direct_shear
run_direct_shear(tiny_config(), sys.argv[2], NORMAL_STRESS_KPA, 1.0e6, sys.argv[3])
print(sorted(name for name in ("xarray", "pandas") if name in sys.modules))
"""


def test_a_run_loads_neither_xarray_nor_pandas(tiny_specimen_file, tmp_path):
    """Run alone, the run's process reads its specimen and writes its file without them."""
    out = subprocess.run(
        [sys.executable, "-c", RUN_ALONE, str(TESTS), str(tiny_specimen_file), tmp_path / "r.nc"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    assert out.strip().splitlines()[-1] == "[]"
    with xr.open_dataset(tmp_path / "r.nc") as ds:
        assert float(ds["shear_stress"].max()) > 0
