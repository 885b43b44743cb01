"""Gather run files into one labelled dataset on a common shear-strain grid.

Each run's time series is interpolated (linearly) onto the grid; per-run scalars (peak shear
stress and the strain at it, porosities, inertial number, servo statistics...) keep their own
variables. Snapshots stay in the run files; ``run_file`` says where each run is.
"""

import json
from pathlib import Path

import numpy as np
import xarray as xr

from .. import __version__
from ..store.provenance import HOST_KEYS
from .strength import peak_strength, strength_table

# run-file name -> dataset name (the measured normal stress must not clash with the
# normal_stress coordinate, the target)
SERIES = {
    "shear_stress": "shear_stress",
    "normal_stress": "measured_normal_stress",
    "vertical_displacement": "vertical_displacement",
    "axial_strain": "axial_strain",
    "coordination_number": "coordination_number",
    "unbalanced_force_ratio": "unbalanced_force_ratio",
    "servo_error": "servo_error",
    "friction_dissipation": "friction_dissipation",
    "damping_dissipation": "damping_dissipation",
    "boundary_work": "boundary_work",
    "energy_balance_error": "energy_balance_error",
}

SCALARS = {
    "peak_shear_stress": ("Pa", "largest recorded shear stress"),
    "strain_at_peak": ("1", "shear strain at the largest recorded shear stress"),
    "mean_normal_stress": ("Pa", "mean normal stress during shearing"),
    "normal_stress_std": ("Pa", "standard deviation of the normal stress during shearing"),
    "max_compression": ("m", "largest downward top-plate displacement (positive)"),
    "final_vertical_displacement": ("m", "top-plate displacement at the end of shearing"),
    "specimen_porosity": ("1", "porosity of the generated specimen"),
    "consolidated_porosity": ("1", "porosity after consolidation"),
    "inertial_number": ("1", "inertial number of the shearing"),
    "max_energy_balance_error": ("1", "largest relative energy balance error"),
    "steps": ("1", "time steps of the run"),
    "base_load_ratio_at_peak": (
        "1",
        "bottom's vertical load / top plate's at the peak (above about 1: clumps wedged "
        "under the upper box carry the peak)",
    ),
}


def strain_grid(max_shear_strain, interval):
    n = int(round(max_shear_strain / interval))
    return np.linspace(0.0, n * interval, n + 1)


def run_scalars(ds):
    sigma = ds["normal_stress"].values[1:] if ds.sizes["record"] > 1 else ds["normal_stress"].values
    dz = ds["vertical_displacement"].values
    peak = peak_strength(ds, 1, dim="record")
    return {
        "peak_shear_stress": float(peak["peak_shear_strength"]),
        "strain_at_peak": float(peak["strain_at_peak"]),
        "mean_normal_stress": float(sigma.mean()),
        "normal_stress_std": float(sigma.std()),
        "max_compression": float(max(0.0, -dz.min())),
        "final_vertical_displacement": float(dz[-1]),
        "specimen_porosity": float(ds.attrs.get("specimen_porosity", np.nan)),
        "consolidated_porosity": float(ds.attrs.get("consolidated_porosity", np.nan)),
        "inertial_number": float(ds.attrs["inertial_number"]),
        "max_energy_balance_error": float(np.abs(ds["energy_balance_error"].values).max()),
        "steps": float(ds.attrs["steps"]),
        "base_load_ratio_at_peak": float(ds.attrs.get("base_load_ratio_at_peak", np.nan)),
    }


def gather(runs, dims, grid):
    """runs: list of (labels: {dim: value}, path); dims: the label dims in order.

    Returns a Dataset with dims (*dims, shear_strain); missing combinations are NaN.
    """
    coords = {d: sorted({labels[d] for labels, _ in runs}) for d in dims}
    shape = tuple(len(coords[d]) for d in dims)
    series = {name: np.full((*shape, len(grid)), np.nan) for name in SERIES.values()}
    scalars = {name: np.full(shape, np.nan) for name in SCALARS}
    files = np.full(shape, "", dtype=object)
    quality = np.full(shape, "", dtype=object)  # "": no such run
    units, long_names = {}, {}
    run_attrs = []
    for labels, path in runs:
        index = tuple(coords[d].index(labels[d]) for d in dims)
        with xr.open_dataset(path) as ds:
            strain = ds["shear_strain"].values
            for source, name in SERIES.items():
                series[name][index] = np.interp(grid, strain, ds[source].values, right=np.nan)
                units[name] = ds[source].attrs["units"]
                long_names[name] = ds[source].attrs["long_name"]
            for name, value in run_scalars(ds).items():
                scalars[name][index] = value
            run_attrs.append(dict(ds.attrs))
            quality[index] = str(ds.attrs.get("quality", "unknown: written before quality gates"))
        files[index] = str(Path(path))
    all_dims = (*dims, "shear_strain")
    data = {
        name: (all_dims, values, {"units": units[name], "long_name": long_names[name]})
        for name, values in series.items()
    }
    for name, values in scalars.items():
        data[name] = (dims, values, {"units": SCALARS[name][0], "long_name": SCALARS[name][1]})
    data["run_file"] = (dims, files.astype(str), {"long_name": "run file (snapshots live there)"})
    data["quality"] = (
        dims,
        quality.astype(str),
        {"long_name": 'quality gates of the run: "passed" or "failed: <reasons>"'},
    )
    ds = xr.Dataset(data)
    ds = ds.assign_coords({d: coords[d] for d in dims})
    ds = ds.assign_coords(shear_strain=("shear_strain", grid))
    ds["shear_strain"].attrs.update(units="1", long_name="shear strain delta / B")
    for d, (unit, name) in _COORDINATE_ATTRS.items():
        if d in ds.coords:
            ds[d].attrs.update(units=unit, long_name=name)
    ds.attrs.update(dataset_attributes(run_attrs, dims))
    return ds


def _distinct(values):
    """One value, or the distinct values joined by '; ' (runs made by different code)."""
    values = sorted({str(v) for v in values})
    return values[0] if len(values) == 1 else "; ".join(values)


def dataset_attributes(run_attrs, dims):
    """Global attributes of a gathered dataset: CF conventions, a title and the provenance
    of its runs (git commit, engine version, config; for a calibration, its gradation)."""
    kind = "calibration" if "stiffness" in dims else "campaign"
    attrs = {
        "Conventions": "CF-1.8",
        "title": f"rockshear {kind}: direct shear tests on a common shear-strain grid",
        "history": f"gathered from {len(run_attrs)} run files by rockshear {__version__}",
    }
    for key in ("rockshear_version", "git_commit", "engine_version", *HOST_KEYS):
        attrs[key] = _distinct(a.get(key, "unknown") for a in run_attrs)
    configs = sorted({a.get("config", "{}") for a in run_attrs})
    attrs["config"] = (
        configs[0] if len(configs) == 1 else json.dumps([json.loads(c) for c in configs])
    )
    if kind == "calibration":
        attrs["gradation"] = _distinct(a.get("specimen_gradation", "unknown") for a in run_attrs)
    return attrs


_COORDINATE_ATTRS = {
    "gradation": ("1", "gradation"),
    "normal_stress": ("kPa", "target normal stress"),
    "replicate": ("1", "replicate (specimen seed)"),
    "stiffness": ("N/m", "particle normal and shear stiffness"),
}


def with_quality(table, ds, exclude_failed=False):
    """A per-run table (columns named after ``ds``'s run dims, normal_stress as
    normal_stress_kpa) with each run's ``quality``; ``exclude_failed`` drops the runs whose
    quality is not "passed" (config ``analysis.exclude_failed``)."""
    if "quality" not in ds:
        return table.assign(quality="unknown: dataset without quality")
    frame = ds["quality"].to_dataframe().reset_index()
    frame = frame.rename(columns={"normal_stress": "normal_stress_kpa"})
    keys = [c for c in frame.columns if c != "quality" and c in table.columns]
    out = table.merge(frame[[*keys, "quality"]], on=keys, how="left")
    if exclude_failed:
        out = out[out["quality"] == "passed"].reset_index(drop=True)
    return out


def marked_strength_table(ds, analysis, exclude_failed):
    """The strength table of a campaign dataset (``analysis``: the config's analysis
    section) with each run's quality; ``exclude_failed`` drops the failed runs."""
    table = strength_table(ds, analysis["smoothing_records"], analysis["residual_strain_window"])
    return with_quality(table, ds, exclude_failed)


def passed_runs(ds):
    """``ds`` with every per-run variable of a run whose quality is not "passed" set to NaN
    (the dimension stays, so means over replicates skip it). Counts: ds.attrs
    ``excluded_runs``."""
    if "quality" not in ds:
        return ds
    failed = (ds["quality"] != "passed") & (ds["quality"] != "")
    out = ds.copy()
    for name, variable in ds.data_vars.items():
        if set(failed.dims) <= set(variable.dims) and variable.dtype.kind == "f":
            out[name] = variable.where(~failed)
    out.attrs["excluded_runs"] = int(failed.sum())
    return out
