"""Specimens and runs as netCDF files, written atomically.

Every variable carries CF-style ``units`` and ``long_name``; provenance goes in the global
attributes. Specimen and run files go through ``store.netcdf`` (netCDF4 alone: a simulation
loads no xarray); the analysis's datasets (xarray) through ``write_atomically``. Writing goes
to a temporary name in the same folder, then a rename, so a failed or interrupted run never
leaves a half-written file where a finished one belongs.
"""

import json
from pathlib import Path

import numpy as np

from ..errors import InputError
from .files import write_atomically_with, write_text_atomically
from .netcdf import COMPRESSION_LEVEL, Fields, Variable
from .netcdf import read as read_fields
from .netcdf import write as write_fields
from .provenance import provenance
from .specimen import Specimen

XYZ = ("x", "y", "z")
QUATERNION = ("w", "x", "y", "z")
RECORD_COORDINATES = ("time", "shear_strain")


def variable(dims, data, units, long_name, **attrs):
    return Variable(dims, data, {"units": units, "long_name": long_name, **attrs})


def labels(dim, names):
    """A coordinate of names (the vector components, the templates)."""
    return Variable((dim,), np.asarray(list(names), dtype=str))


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


def compression(dataset, level=COMPRESSION_LEVEL):
    """zlib encoding for every numeric variable and coordinate (strings stay uncompressed:
    netCDF4 cannot deflate variable-length strings)."""
    return {
        name: {"zlib": True, "complevel": level}
        for name, var in dataset.variables.items()
        if var.dtype.kind in "biuf" and var.ndim > 0
    }


def write_atomically(dataset, path):
    """An xarray Dataset to netCDF, zlib-compressed, written atomically."""
    write_atomically_with(lambda tmp: dataset.to_netcdf(tmp, encoding=compression(dataset)), path)


def write_file(fields, path):
    """A specimen's or run's Fields to netCDF, zlib-compressed, written atomically."""
    write_atomically_with(lambda tmp: write_fields(fields, tmp), path)


def write_table(frame, path):
    """A tidy table as CSV (floats with 6 significant digits), written atomically."""
    write_text_atomically(frame.to_csv(index=False, float_format="%.6g"), path)


def save_figure(figure, path, dpi=150):
    """A matplotlib Figure to PNG or PDF (by the suffix), written atomically."""
    write_atomically_with(lambda tmp: figure.savefig(tmp, dpi=dpi), path)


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
        "template_name": labels("template", specimen.template_names),
        "xyz": labels("xyz", XYZ),
        "quaternion": labels("quaternion", QUATERNION),
    }
    return Fields({**data, **coords}, tuple(coords), attrs)


SPECIMEN_VARIABLES = (
    "position",
    "template_orientation",
    "template",
    "parent_diameter",
    "mass",
    "member_template",
    "member_centre",
    "member_radius",
    "template_name",
)
SPECIMEN_ATTRIBUTES = ("gradation", "seed", "top_plate_z")
EXPECTED_SPECIMEN = "expected a specimen file written by `rockshear specimen`"


def _open_specimen(path):
    """The file's Fields, or InputError naming it: truncated, not netCDF, not a specimen."""
    try:
        ds = read_fields(path)
    except (OSError, ValueError, RuntimeError) as error:
        reason = getattr(error, "strerror", None) or str(error).split("\n")[0]
        what = (
            "is not a netCDF file"
            if "Unknown file format" in reason
            else f"cannot be read as netCDF ({reason}: truncated or damaged?)"
        )
        raise InputError(f"SPECIMEN: {path} {what}; {EXPECTED_SPECIMEN}") from None
    missing = [n for n in SPECIMEN_VARIABLES if n not in ds]
    missing += [n for n in SPECIMEN_ATTRIBUTES if n not in ds.attrs]
    if missing:
        kind = "a run file of `rockshear shear`" if "shear_stress" in ds else "not a specimen"
        raise InputError(
            f"SPECIMEN: {path} is {kind} (no {', '.join(missing[:3])}); {EXPECTED_SPECIMEN}"
        )
    return ds


def read_specimen(path):
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"SPECIMEN: file not found: {path}")
    ds = _open_specimen(path)
    names = [str(n) for n in ds["template_name"].data]
    member_template = ds["member_template"].data
    rows = np.column_stack([ds["member_centre"].data, ds["member_radius"].data])
    metadata = {k: v for k, v in ds.attrs.items()}
    return Specimen(
        gradation=str(ds.attrs["gradation"]),
        seed=int(ds.attrs["seed"]),
        position=ds["position"].data,
        template_orientation=ds["template_orientation"].data,
        template=ds["template"].data.astype(np.int64),
        parent_diameter=ds["parent_diameter"].data,
        mass=ds["mass"].data,
        template_names=names,
        template_members=[rows[member_template == k] for k in range(len(names))],
        top_plate_z=float(ds.attrs["top_plate_z"]),
        metadata=metadata,
    )


# --- runs ------------------------------------------------------------------------------------
SNAPSHOT_BODY_VARIABLES = (
    ("body_position", "clump centroid", ("snapshot", "body", "xyz"), "m"),
    (
        "body_quaternion",
        "clump orientation, principal frame to world (w, x, y, z)",
        ("snapshot", "body", "quaternion"),
        "1",
    ),
    (
        "body_displacement",
        "clump displacement since shearing began",
        ("snapshot", "body", "xyz"),
        "m",
    ),
    (
        "body_velocity",
        "clump centroid velocity (leapfrog half step before the snapshot)",
        ("snapshot", "body", "xyz"),
        "m/s",
    ),
)
SNAPSHOT_CONTACT_VARIABLES = (
    ("contact_body1", "first body of the contact", "1", ()),
    ("contact_body2", "second body of the contact (-1 - k: wall k)", "1", ()),
    ("contact_point", "contact point", "m", ("xyz",)),
    ("contact_normal", "unit normal, from body 2 towards body 1", "1", ("xyz",)),
    ("contact_normal_force", "normal force magnitude", "N", ()),
    ("contact_force", "total contact force on body 1", "N", ("xyz",)),
    (
        "contact_branch",
        "branch vector from body 2 (or the wall point) to body 1",
        "m",
        ("xyz",),
    ),
)
# the specimen's attributes a run file repeats, as specimen_<name>
SPECIMEN_ATTRIBUTES = (
    "porosity",
    "bulk_density",
    "coordination_number",
    "gradation",
    "seed",
    "particle_count",
    "specimen_height",
    "preparation_method",
    "preparation_friction",
    "max_preparation_stress",
    "porosity_error",
    "mechanical_coordination_number",
)


def _record_variables(test, recorded):
    """The time series, one variable per column of ``test.records``."""
    records = np.asarray(test.records, dtype=np.float64).reshape(-1, len(recorded))
    return {
        name: variable(("record",), records[:, k], units, long_name)
        for k, (name, (units, long_name)) in enumerate(recorded.items())
    }


def _snapshot_variables(snaps):
    """Each snapshot's strain and time, its clumps' state, and its contact list (one ragged
    array: ``snapshot_contact_count`` contacts per snapshot)."""
    data = {
        "snapshot_shear_strain": variable(
            ("snapshot",), [s["snapshot_shear_strain"] for s in snaps], "1", "shear strain reached"
        ),
        "snapshot_time": variable(
            ("snapshot",), [s["snapshot_time"] for s in snaps], "s", "time since shearing began"
        ),
    }
    for name, long_name, dims, units in SNAPSHOT_BODY_VARIABLES:
        if all(name in s for s in snaps):  # a checkpoint of an older run may lack one
            data[name] = variable(dims, np.stack([s[name] for s in snaps]), units, long_name)
    counts = [len(s["contact_normal_force"]) for s in snaps]
    data["snapshot_contact_count"] = variable(
        ("snapshot",),
        counts,
        "1",
        "contacts of each snapshot in the contact list",
        sample_dimension="contact",
    )
    for name, long_name, units, trailing in SNAPSHOT_CONTACT_VARIABLES:
        values = np.concatenate([np.asarray(s[name]) for s in snaps])
        data[name] = variable(("contact", *trailing), values, units, long_name)
    return data


def _clump_variables(test):
    """Per clump and per member sphere: its band, parent and template, and the member
    spheres in each clump's principal frame (with the snapshots' positions and quaternions
    they place every sphere, for figures and VTK, without the engine)."""
    spheres = test.sim.spheres
    return {
        "layer": variable(
            ("body",), test.layer, "1", "horizontal band at the end of consolidation"
        ),
        "parent_diameter": variable(
            ("body",), test.specimen.parent_diameter, "m", "diameter of the parent sphere"
        ),
        "template": variable(("body",), test.specimen.template, "1", "clump template index"),
        "sphere_body": variable(("sphere",), spheres.body, "1", "clump of each member sphere"),
        "sphere_offset": variable(
            ("sphere", "xyz"),
            spheres.offset,
            "m",
            "member sphere centre in the clump principal frame",
        ),
        "sphere_radius": variable(("sphere",), spheres.radius, "m", "member sphere radius"),
    }


def _run_coordinates(test, snaps):
    """The labels of the vector components, the templates and the snapshots."""
    coords = {
        "xyz": labels("xyz", XYZ),
        "quaternion": labels("quaternion", QUATERNION),
        "template_name": labels("template", test.specimen.template_names),
    }
    if snaps:
        coords["snapshot_strain"] = variable(
            ("snapshot",), [s["snapshot_strain"] for s in snaps], "1", "requested snapshot strain"
        )
    return coords


def _run_attributes(test, specimen_path, config_slice):
    """The test's conditions, consolidation, quality gates, the specimen's state and the
    provenance."""
    specimen_attrs = {
        f"specimen_{k}": v for k, v in test.specimen.metadata.items() if k in SPECIMEN_ATTRIBUTES
    }
    return {
        "title": (
            f"rockshear direct shear test, gradation {test.specimen.gradation}, "
            f"{test.normal_stress / 1e3:g} kPa, stiffness {test.stiffness:g} N/m"
        ),
        "Conventions": "CF-1.8",
        "normal_stress_target": test.normal_stress,
        "normal_stress_target_units": "Pa",
        "particle_stiffness": test.stiffness,
        "particle_stiffness_units": "N/m",
        "shear_velocity": test.shear_velocity,
        "shear_velocity_units": "m/s",
        "inertial_number": test.inertial_number,
        "overconsolidation_ratio": test.overconsolidation_ratio,
        "time_step": test.sim.dt,
        "steps": test.sim.step,
        "specimen_file": str(specimen_path),
        "warnings": "; ".join(test.state["warnings"]),
        "config": json.dumps(config_slice, sort_keys=True),
        **_attributes(test.state["consolidation"]),
        # quality gates: normal_stress_error_mean/_sd, energy balance, quality (passed/failed: ...)
        **_attributes(test.quality()),
        **_attributes(specimen_attrs),
        **provenance(),
    }


def run_dataset(test, specimen_path, config_slice, recorded):
    """The time series, snapshots and metadata of a finished DirectShearTest.

    ``recorded`` names the columns of ``test.records``: {name: (units, long_name)}.
    """
    snaps = test.snapshots
    data = {
        **_record_variables(test, recorded),
        **(_snapshot_variables(snaps) if snaps else {}),
        **_clump_variables(test),
    }
    # time and shear strain label the records, so that run.sel(shear_strain=0.05,
    # method="nearest") works once an index is set (rockshear.open_run sets it)
    record_coords = [name for name in RECORD_COORDINATES if name in data]
    coords = _run_coordinates(test, snaps)
    attrs = _run_attributes(test, specimen_path, config_slice)
    return Fields({**data, **coords}, (*record_coords, *coords), attrs)
