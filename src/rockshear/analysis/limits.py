"""The porosity limits of the clump set and where the specimens' porosity sits among them.

n_max (the loosest packing: a deposit at full friction under a light plate) and n_min (the
densest: frictionless clumps pressed at 200 kPa) come from specimen files; n_cs, the
critical-state porosity, from the shear zone of a run at large strain. With void ratios
e = n / (1 - n):

    relative density  D_r = (e_max - e) / (e_max - e_min)
    state parameter   psi = e - e_cs      (Been & Jefferies: > 0 contracts, < 0 dilates)

e is the specimen's mean porosity, but n_cs is measured in a band about the shear plane,
away from the top plate and the bottom, where the walls leave the packing looser. The same
band at the start of shearing (n_shear_zone_start) gives the shear zone's own state
parameter, band against band.
"""

import numpy as np
import pandas as pd
import xarray as xr

from .geometry import at_snapshot_time, box_dimensions, sphere_centres


def void_ratio(porosity):
    return porosity / (1.0 - porosity)


def sphere_volume_in_slab(z, radius, low, high):
    """Volume (m^3) of each sphere (centre height ``z``, ``radius``) between the planes
    z = low and z = high: the sphere's volume below high minus that below low, each a
    spherical cap pi h^2 (3 r - h) / 3 of height h = clip(plane - (z - r), 0, 2 r)."""

    def below(plane):
        h = np.clip(plane - (z - radius), 0.0, 2.0 * radius)
        return np.pi * h**2 * (3.0 * radius - h) / 3.0

    return below(high) - below(low)


def shear_zone_porosity(run, band_diameters=3.0, snapshot=-1):
    """Porosity of the horizontal band of ``band_diameters`` mean parent diameters centred
    on the shear plane, at a snapshot (default the last), over the boxes' overlap
    L (B - delta): member spheres are cut exactly by the band's planes (spherical caps), and
    each clump's members are scaled to its true volume (the parent's: overlapping members
    would count twice). A member counts where its centre lies along y."""
    box = box_dimensions(run)
    diameter = run["parent_diameter"].values
    thickness = band_diameters * float(diameter.mean())
    snapshot = snapshot % run.sizes["snapshot"]
    centres = sphere_centres(run, snapshot)
    radius = run["sphere_radius"].values
    body = run["sphere_body"].values.astype(np.int64)
    members = np.bincount(body, 4.0 / 3.0 * np.pi * radius**3, minlength=diameter.size)
    scale = (np.pi / 6.0 * diameter**3 / members)[body]
    delta = at_snapshot_time(run, "shear_displacement", snapshot)
    plane = 0.5 * box["height"]
    cut = sphere_volume_in_slab(
        centres[:, 2], radius, plane - 0.5 * thickness, plane + 0.5 * thickness
    )
    overlap = (centres[:, 1] > delta) & (centres[:, 1] < box["width"])
    solid = float(np.sum((scale * cut)[overlap]))
    return 1.0 - solid / (box["length"] * (box["width"] - delta) * thickness)


NAMES = {
    "loosest": "n_max",
    "densest": "n_min",
    "critical_state": "n_cs",
    "shear_zone_start": "n_shear_zone_start",
}


def limits_table(limit_specimens, critical_runs, target_porosity, band_diameters):
    """Per gradation: n_max, n_min, n_cs and n_shear_zone_start (the band of n_cs at the
    start of shearing) as means over their files, with the standard deviation
    ``<name>_sd`` and the number of files ``<name>_files``; the target and its relative
    density and state parameter (from the means), and the shear zone's own state
    parameter e(n_shear_zone_start) - e(n_cs).

    ``limit_specimens``: [(labels {limit, gradation, replicate}, specimen file)];
    ``critical_runs``: [(labels {gradation, replicate}, run file)]."""
    rows = []
    for labels, path in limit_specimens:
        with xr.open_dataset(path) as ds:
            rows.append({**labels, "porosity": float(ds.attrs["porosity"])})
    for labels, path in critical_runs:
        with xr.open_dataset(path) as ds:
            run = ds.load()
        for limit, snapshot in (("critical_state", -1), ("shear_zone_start", 0)):
            porosity = shear_zone_porosity(run, band_diameters, snapshot)
            rows.append({**labels, "limit": limit, "porosity": porosity})
    frame = pd.DataFrame(rows).replace({"limit": NAMES})
    by_limit = frame.groupby(["gradation", "limit"])["porosity"]
    table = by_limit.mean().unstack("limit")
    spread = by_limit.std(ddof=1).unstack("limit").add_suffix("_sd")
    files = by_limit.size().unstack("limit", fill_value=0).add_suffix("_files")
    table = pd.concat([table, spread, files], axis=1).reset_index()
    table.columns.name = None
    table["n_target"] = target_porosity
    e = void_ratio(table["n_target"])
    if {"n_max", "n_min"} <= set(table):
        e_max, e_min = void_ratio(table["n_max"]), void_ratio(table["n_min"])
        table["relative_density"] = (e_max - e) / (e_max - e_min)
    if "n_cs" in table:
        e_cs = void_ratio(table["n_cs"])
        table["state_parameter"] = e - e_cs
        # the same band at the start of shearing: the walls leave a looser rim, so the
        # shear zone starts denser than the specimen's mean porosity
        table["state_parameter_shear_zone"] = void_ratio(table["n_shear_zone_start"]) - e_cs
    return table
