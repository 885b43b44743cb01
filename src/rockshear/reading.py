"""Reading results back: run files and aggregated datasets as xarray Datasets.

    import rockshear
    run = rockshear.open_run("results/runs/campaign/C/100kPa/seed1.nc")
    run["shear_stress"].sel(shear_strain=0.05, method="nearest")
    spheres = rockshear.snapshot_spheres(run, strain=0.055)   # centres, radii, layers
    contacts = rockshear.snapshot_contacts(run, strain=0.055) # points, forces, branches
    campaign = rockshear.open_campaign("results/datasets/campaign.nc")

Everything is loaded into memory (run files and datasets are small) and the file is closed.
No engine import: numpy and xarray over the files only.
"""

import numpy as np
import xarray as xr

from .analysis import geometry

RECORD_COORDINATES = ("time", "shear_strain")


def open_run(path):
    """A run file as a Dataset whose ``record`` dimension is indexed by ``shear_strain`` and
    ``time`` (so ``.sel(shear_strain=0.05, method="nearest")`` works).

    Run files that hold them as plain variables (older files) are read the same way.
    """
    run = xr.load_dataset(path)
    present = [name for name in RECORD_COORDINATES if name in run.variables]
    run = run.set_coords(present)
    for name in present:
        if run[name].dims == ("record",) and name not in run.indexes:
            run = run.set_xindex(name)
    return run


def open_campaign(path):
    """An aggregated dataset (campaign.nc or calibration.nc): dims such as gradation or
    stiffness, normal_stress (kPa), replicate and shear_strain."""
    return xr.load_dataset(path)


def snapshot_index(run, snapshot=None, strain=None):
    """The snapshot index: ``snapshot`` itself, or the one nearest the shear ``strain``."""
    if (snapshot is None) == (strain is None):
        raise ValueError("give exactly one of snapshot (an index) or strain (a shear strain)")
    if "snapshot_shear_strain" not in run:
        raise ValueError("the run file has no snapshots")
    if strain is not None:
        return int(np.argmin(np.abs(run["snapshot_shear_strain"].values - strain)))
    count = run.sizes["snapshot"]
    if not -count <= snapshot < count:
        raise IndexError(f"snapshot {snapshot} out of range: the run has {count}")
    return int(snapshot) % count


def snapshot_spheres(run, snapshot=None, strain=None):
    """Every member sphere at one snapshot: a Dataset over ``sphere`` with ``centre`` (m,
    world frame), ``radius`` (m), ``body`` and the body's ``layer`` and displacement."""
    k = snapshot_index(run, snapshot, strain)
    body = run["sphere_body"].values
    data = {
        "centre": (
            ("sphere", "xyz"),
            geometry.sphere_centres(run, k),
            {"units": "m", "long_name": "member sphere centre"},
        ),
        "radius": run["sphere_radius"].variable,
        "body": run["sphere_body"].variable,
    }
    if "layer" in run:
        data["layer"] = (("sphere",), run["layer"].values[body], run["layer"].attrs)
    if "body_displacement" in run:
        data["body_displacement"] = (
            ("sphere", "xyz"),
            run["body_displacement"].values[k][body],
            run["body_displacement"].attrs,
        )
    attrs = {
        "snapshot": k,
        "shear_strain": float(run["snapshot_shear_strain"].values[k]),
        "time": float(run["snapshot_time"].values[k]),
    }
    return xr.Dataset(data, coords={"xyz": run["xyz"].values}, attrs=attrs)


def snapshot_contacts(run, snapshot=None, strain=None, particles_only=False):
    """The contacts of one snapshot (the ``contact_*`` variables); ``particles_only`` drops
    the particle-wall contacts (contact_body2 < 0)."""
    k = snapshot_index(run, snapshot, strain)
    contacts = geometry.contacts_at(run, k)
    if particles_only:
        contacts = geometry.particle_contacts(contacts)
    return contacts.assign_attrs(
        snapshot=k, shear_strain=float(run["snapshot_shear_strain"].values[k])
    )
