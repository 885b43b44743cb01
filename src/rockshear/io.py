"""Specimens and runs as netCDF files (through xarray), written atomically.

Every variable carries CF-style ``units`` and ``long_name``; provenance goes in the global
attributes. Writing goes to a temporary name in the same folder, then a rename, so a
failed or interrupted run never leaves a half-written file where a finished one belongs.
"""

import json
import os
from pathlib import Path

import numpy as np
import xarray as xr

from .protocol.specimen import Specimen
from .provenance import provenance

XYZ = ("x", "y", "z")
QUATERNION = ("w", "x", "y", "z")


def variable(dims, data, units, long_name, **attrs):
    return xr.Variable(dims, np.asarray(data), {"units": units, "long_name": long_name, **attrs})


def _attributes(metadata):
    """netCDF attributes accept numbers and strings only."""
    out = {}
    for key, value in metadata.items():
        if isinstance(value, bool):
            value = int(value)
        if isinstance(value, (int, float, str, np.integer, np.floating)):
            out[key] = value
        else:
            out[key] = json.dumps(value)
    return out


def write_atomically(dataset, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        dataset.to_netcdf(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


# --- specimens -------------------------------------------------------------------------------
def specimen_dataset(specimen: Specimen, config_slice):
    members = specimen.template_members
    member_template = np.concatenate([np.full(len(m), k) for k, m in enumerate(members)])
    rows = np.concatenate(members)
    data = {
        "position": variable(("body", "xyz"), specimen.position, "m", "clump centroid"),
        "template_orientation": variable(
            ("body", "quaternion"),
            specimen.template_orientation,
            "1",
            "rotation from the template frame to the world frame (w, x, y, z)",
        ),
        "template": variable(("body",), specimen.template, "1", "clump template index"),
        "parent_diameter": variable(
            ("body",), specimen.parent_diameter, "m", "diameter of the parent sphere"
        ),
        "mass": variable(("body",), specimen.mass, "kg", "clump mass"),
        "member_template": variable(
            ("member",), member_template, "1", "template of each template member sphere"
        ),
        "member_centre": variable(
            ("member", "xyz"), rows[:, :3], "1", "member centre in template units"
        ),
        "member_radius": variable(("member",), rows[:, 3], "1", "member radius in template units"),
    }
    attrs = {
        **_attributes(specimen.metadata),
        "top_plate_z": specimen.top_plate_z,
        "config": json.dumps(config_slice, sort_keys=True),
        **provenance(),
        "title": f"rockshear specimen, gradation {specimen.gradation}, seed {specimen.seed}",
        "Conventions": "CF-1.8",
    }
    coords = {
        "template_name": ("template", specimen.template_names),
        "xyz": ("xyz", list(XYZ)),
        "quaternion": ("quaternion", list(QUATERNION)),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def read_specimen(path):
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"SPECIMEN: file not found: {path}")
    with xr.open_dataset(path) as ds:
        ds = ds.load()
    names = [str(n) for n in ds["template_name"].values]
    member_template = ds["member_template"].values
    rows = np.column_stack([ds["member_centre"].values, ds["member_radius"].values])
    metadata = {k: v for k, v in ds.attrs.items()}
    return Specimen(
        gradation=str(ds.attrs["gradation"]),
        seed=int(ds.attrs["seed"]),
        position=ds["position"].values,
        template_orientation=ds["template_orientation"].values,
        template=ds["template"].values.astype(np.int64),
        parent_diameter=ds["parent_diameter"].values,
        mass=ds["mass"].values,
        template_names=names,
        template_members=[rows[member_template == k] for k in range(len(names))],
        top_plate_z=float(ds.attrs["top_plate_z"]),
        metadata=metadata,
    )
