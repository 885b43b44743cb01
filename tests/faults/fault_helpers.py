"""What the fault tests share: the tiny config as a file, and run files compared variable
by variable."""

import numpy as np
import xarray as xr
import yaml

from tiny_campaign import TINY


def tiny_config_file(path, **test_overrides):
    config = yaml.safe_load(yaml.safe_dump(TINY))
    config["test"].update(test_overrides)
    path.write_text(yaml.safe_dump(config))
    return path


def assert_same_run(a, b):
    """Every variable and coordinate equal, bit for bit (the provenance may differ)."""
    with xr.open_dataset(a) as x, xr.open_dataset(b) as y:
        assert sorted(x.variables) == sorted(y.variables)
        for name in x.variables:
            u, v = x[name].values, y[name].values
            if u.dtype.kind in "fc":
                assert np.array_equal(u, v, equal_nan=True), name
            else:
                assert np.array_equal(u, v), name
        for key in ("steps", "quality", "normal_stress_error_mean", "normal_stress_error_sd"):
            assert str(x.attrs[key]) == str(y.attrs[key]), key
