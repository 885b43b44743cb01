"""Assert the dims of the small campaign's datasets."""

import sys
from pathlib import Path

import numpy as np
import xarray as xr

folder = Path(sys.argv[1])
expected = {
    "campaign.nc": ("gradation", "normal_stress", "replicate", "shear_strain"),
    "calibration.nc": ("stiffness", "normal_stress", "replicate", "shear_strain"),
}
for name, dims in expected.items():
    ds = xr.open_dataset(folder / name)
    assert ds["shear_stress"].dims == dims, (name, ds["shear_stress"].dims)
    assert np.isfinite(ds["peak_shear_stress"].values).all(), name
    assert ds["measured_normal_stress"].dims == dims, name
    for var in ds.data_vars.values():
        assert "long_name" in var.attrs
    for key in ("Conventions", "title", "git_commit", "engine_version", "config"):
        assert key in ds.attrs, (name, key)
    print(name, dict(ds.sizes))
