"""Laboratory reference: the study's fitted values, or the user's own laboratory curves.

The study publishes fitted envelopes only (eq. 1, tau_f = a sigma_n^b in kPa) and, at 200 kPa,
the maximum compression and the critical shear strain per gradation
(``resources/lab/study_2014.yaml``). A user may add measured curves as a CSV (format in
``resources/lab/README.md``); they then replace the fitted values everywhere.

The study's file ships inside the package too (``STUDY_REFERENCE``), so that an installed
wheel finds it without a checkout.
"""

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr
import yaml

from .strength import dilation, fit_power_law, peak_strength

# the package's copy of resources/lab/study_2014.yaml (a test keeps the two identical)
STUDY_REFERENCE = Path(__file__).resolve().parent / "data" / "study_2014.yaml"


def study_reference_path(path=None):
    """``path`` if it exists, else the shipped study file when ``path`` names it (or is None):
    a config's default ``resources/lab/study_2014.yaml`` works outside a checkout."""
    if path is not None and (Path(path).exists() or Path(path).name != STUDY_REFERENCE.name):
        return Path(path)
    return STUDY_REFERENCE


CURVE_COLUMNS = {
    "gradation": str,
    "normal_stress_kpa": float,
    "shear_strain": float,
    "shear_stress_kpa": float,
    "vertical_displacement_mm": float,
}


class LabDataError(ValueError):
    """A malformed laboratory file: the message names the file, line and column."""


@dataclass
class LabReference:
    envelopes: pd.DataFrame  # gradation, a, b, r_squared (kPa units), kind
    dilation: (
        pd.DataFrame
    )  # gradation, normal_stress_kpa, max_compression_mm, critical_shear_strain
    source: str  # one line for captions and tables
    kind: str  # "fitted" (the study's values) or "measured" (user curves)
    curves: xr.Dataset | None = None  # on the campaign layout, when user curves are given

    def peak_strength_kpa(self, gradation, normal_stress_kpa):
        """tau_f = a sigma_n^b, kPa: eq. 1, or the envelope fitted to the user's curves."""
        stress = np.asarray(normal_stress_kpa, dtype=float)
        envelopes = self.envelopes.set_index("gradation")
        if gradation not in envelopes.index:  # a gradation the laboratory never tested
            return np.full_like(stress, np.nan)
        row = envelopes.loc[gradation]
        return row["a"] * stress ** row["b"]


def read_study_reference(path=None):
    """The study's fitted values (kind: fitted); ``path`` None: the shipped study file."""
    with open(study_reference_path(path)) as f:
        data = yaml.safe_load(f)
    envelopes = pd.DataFrame(
        [
            {
                "gradation": g,
                "a": e["a"],
                "b": e["b"],
                "r_squared": e["r_squared"],
                "kind": "fitted",
            }
            for g, e in data["envelopes"].items()
        ]
    )
    d = data["dilation_at_200kpa"]
    dilation = pd.DataFrame(
        [
            {
                "gradation": g,
                "normal_stress_kpa": float(d["normal_stress_kpa"]),
                "max_compression_mm": float(d["max_compression_mm"][g]),
                "critical_shear_strain": float(d["critical_shear_strain_percent"][g]) / 100.0,
            }
            for g in d["max_compression_mm"]
        ]
    )
    s = data["source"]
    source = f"{s['journal']} {s['year']}, doi:{s['doi']} (fitted values, eq. 1)"
    return LabReference(envelopes, dilation, source, kind=str(data["kind"]))


def read_lab_curves(path):
    """A tidy DataFrame of the user's curves; a malformed file fails with line and column."""
    path = Path(path)
    if not path.exists():
        raise LabDataError(f"analysis.lab_curves: file not found: {path}")
    rows = []
    with open(path, newline="") as f:
        lines = [(n, line) for n, line in enumerate(f, start=1) if not line.startswith("#")]
    if not lines:
        raise LabDataError(f"{path}: empty file (expected a header with {list(CURVE_COLUMNS)})")
    header_line, header = lines[0][0], next(csv.reader([lines[0][1]]))
    header = [h.strip() for h in header]
    missing = [c for c in CURVE_COLUMNS if c not in header]
    if missing:
        raise LabDataError(
            f"{path}:{header_line}: missing column(s) {missing}; required: {list(CURVE_COLUMNS)}"
        )
    index = {c: header.index(c) for c in CURVE_COLUMNS}
    for number, line in lines[1:]:
        if not line.strip():
            continue
        fields = next(csv.reader([line]))
        if len(fields) != len(header):
            raise LabDataError(
                f"{path}:{number}: {len(fields)} fields, the header has {len(header)}"
            )
        row = {}
        for column, kind in CURVE_COLUMNS.items():
            text = fields[index[column]].strip()
            try:
                value = kind(text)
            except ValueError:
                raise LabDataError(
                    f"{path}:{number}: column {index[column] + 1} ({column}): "
                    f"{text!r} is not a number"
                ) from None
            if kind is float and not np.isfinite(value):
                raise LabDataError(
                    f"{path}:{number}: column {index[column] + 1} ({column}): not finite"
                )
            row[column] = value
        if row["normal_stress_kpa"] <= 0 or row["shear_strain"] < 0:
            raise LabDataError(
                f"{path}:{number}: normal_stress_kpa must be > 0 and shear_strain >= 0"
            )
        row["line"] = number
        rows.append(row)
    frame = pd.DataFrame(rows)
    if frame.empty:
        raise LabDataError(f"{path}: no data rows")
    for (g, sn), test in frame.groupby(["gradation", "normal_stress_kpa"]):
        if np.any(np.diff(test["shear_strain"].values) <= 0):
            bad = test["line"].values[1:][np.diff(test["shear_strain"].values) <= 0][0]
            raise LabDataError(
                f"{path}:{bad}: column {index['shear_strain'] + 1} (shear_strain): "
                f"must increase within the test {g} at {sn:g} kPa"
            )
    return frame.drop(columns="line")


def curves_dataset(frame, strain_interval=0.001):
    """User curves on the campaign layout (gradation, normal_stress, replicate, shear_strain).

    Each test is interpolated linearly onto a common grid (NaN beyond its last point), in SI
    units like the DEM datasets, so that the same analysis functions apply to both.
    """
    gradations = sorted(frame["gradation"].unique())
    stresses = sorted(frame["normal_stress_kpa"].unique())
    top = frame["shear_strain"].max()
    grid = np.arange(0.0, top + 0.5 * strain_interval, strain_interval)
    shape = (len(gradations), len(stresses), 1, len(grid))
    tau, dz = np.full(shape, np.nan), np.full(shape, np.nan)
    for (g, sn), test in frame.groupby(["gradation", "normal_stress_kpa"]):
        i, j = gradations.index(g), stresses.index(sn)
        x = test["shear_strain"].values
        tau[i, j, 0] = np.interp(grid, x, test["shear_stress_kpa"].values * 1e3, right=np.nan)
        dz[i, j, 0] = np.interp(
            grid, x, test["vertical_displacement_mm"].values * 1e-3, right=np.nan
        )
        tau[i, j, 0][grid < x[0]] = np.nan
        dz[i, j, 0][grid < x[0]] = np.nan
    dims = ("gradation", "normal_stress", "replicate", "shear_strain")
    ds = xr.Dataset(
        {
            "shear_stress": (dims, tau, {"units": "Pa", "long_name": "laboratory shear stress"}),
            "vertical_displacement": (
                dims,
                dz,
                {"units": "m", "long_name": "laboratory vertical displacement"},
            ),
        },
        coords={
            "gradation": gradations,
            "normal_stress": ("normal_stress", stresses, {"units": "kPa"}),
            "replicate": [1],
            "shear_strain": ("shear_strain", grid, {"units": "1"}),
        },
    )
    return ds


def load_reference(study_path, curves_path=None, smoothing_records=5, box_width=None):
    """The reference the analysis compares against: the user's curves when given."""
    study = read_study_reference(study_path)
    if curves_path is None:
        return study
    curves = curves_dataset(read_lab_curves(curves_path))
    peaks = peak_strength(curves, smoothing_records)["peak_shear_strength"] / 1e3
    envelopes = []
    for g in curves["gradation"].values:
        series = peaks.sel(gradation=g).mean("replicate").dropna("normal_stress")
        fit = fit_power_law(series["normal_stress"].values, series.values)
        envelopes.append({"gradation": str(g), **fit, "kind": "measured"})
    dil = dilation(curves, smoothing_records, box_width or 1.0).squeeze("replicate", drop=True)
    rows = []
    for g in curves["gradation"].values:
        for sn in curves["normal_stress"].values:
            point = dil.sel(gradation=g, normal_stress=sn)
            if np.isfinite(float(point["max_compression"])):
                rows.append(
                    {
                        "gradation": str(g),
                        "normal_stress_kpa": float(sn),
                        "max_compression_mm": float(point["max_compression"]) * 1e3,
                        "critical_shear_strain": float(point["critical_shear_strain"]),
                    }
                )
    measured = set(curves["gradation"].values.astype(str))
    # gradations the curves do not cover keep the study's fitted values
    envelopes = pd.concat(
        [pd.DataFrame(envelopes), study.envelopes[~study.envelopes["gradation"].isin(measured)]],
        ignore_index=True,
    )
    rows = pd.concat(
        [pd.DataFrame(rows), study.dilation[~study.dilation["gradation"].isin(measured)]],
        ignore_index=True,
    )
    covers_all = set(study.envelopes["gradation"]) <= measured
    kind = "measured" if covers_all else f"measured for {', '.join(sorted(measured))}, else fitted"
    source = f"laboratory curves {Path(curves_path).name} ({kind})"
    return LabReference(envelopes, rows, source, kind=kind, curves=curves)


def reference_for(study_path, curves_path, analysis_options, box_width):
    """The reference an analysis step compares against: the study's file, the user's curves
    (or None) and the ``analysis:`` options of the config (plain paths and dicts)."""
    return load_reference(
        study_path,
        curves_path,
        smoothing_records=analysis_options["smoothing_records"],
        box_width=box_width,
    )
