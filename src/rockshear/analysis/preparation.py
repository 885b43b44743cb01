"""The preparation study: how each preparation method's specimens respond, next to the
laboratory (eq. 1 peaks and the compression measured at 200 kPa).

Each run file gives one row (its specimen's porosity and mechanical coordination number,
its largest compression and the strain at it, its dilation at the end, its peak); cells
(method, gradation, normal stress) summarise the replicates by mean, standard deviation and
the half-width of the 95 % confidence interval of the mean (Student's t)."""

import numpy as np
import pandas as pd
import xarray as xr

from .intervals import half_width
from .strength import dilation, peak_strength, power_law

ROW_COLUMNS = (
    "porosity",
    "mechanical_coordination_number",
    "max_preparation_stress_kpa",
    "max_compression_mm",
    "strain_at_max_compression",
    "final_dilation_mm",
    "peak_kpa",
)


def run_row(ds, smoothing_records, box_width):
    """One run file's measures (mm and kPa, as the laboratory quotes them)."""
    series = ds.swap_dims({"record": "shear_strain"}) if "record" in ds.dims else ds
    # one coordinate along the curve: the record's time would conflict between the extremes
    series = series[["shear_stress", "vertical_displacement"]].reset_coords(drop=True)
    peak = peak_strength(series, smoothing_records)
    dil = dilation(series, smoothing_records, box_width)
    attrs = ds.attrs
    return {
        "porosity": float(attrs.get("specimen_porosity", np.nan)),
        "mechanical_coordination_number": float(
            attrs.get("specimen_mechanical_coordination_number", np.nan)
        ),
        "max_preparation_stress_kpa": float(attrs.get("specimen_max_preparation_stress", np.nan))
        / 1e3,
        "max_compression_mm": 1e3 * float(dil["max_compression"]),
        "strain_at_max_compression": float(dil["critical_shear_strain"]),
        "final_dilation_mm": 1e3 * float(dil["final_vertical_displacement"]),
        "peak_kpa": float(peak["peak_shear_strength"]) / 1e3,
    }


def preparation_table(rows, reference):
    """Cells of (method, gradation, normal_stress_kpa): mean, sd and 95 % half-width of each
    measure over the replicates, with eq. 1's peak and the laboratory's 200 kPa compression.

    ``rows``: a frame with method, gradation, normal_stress_kpa, replicate and ROW_COLUMNS;
    ``reference``: the laboratory reference (analysis.lab.LabReference)."""
    keys = ["method", "gradation", "normal_stress_kpa"]
    cells = []
    for key, group in rows.groupby(keys, sort=True):
        cell = dict(zip(keys, key, strict=True), replicates=len(group))
        for column in ROW_COLUMNS:
            cell[f"{column}_mean"] = float(group[column].mean())
            cell[f"{column}_sd"] = float(group[column].std(ddof=1)) if len(group) > 1 else np.nan
            cell[f"{column}_ci95"] = half_width(group[column])
        envelope = reference.envelopes.set_index("gradation")
        if cell["gradation"] in envelope.index:
            e = envelope.loc[cell["gradation"]]
            cell["eq1_peak_kpa"] = float(power_law(cell["normal_stress_kpa"], e["a"], e["b"]))
        else:
            cell["eq1_peak_kpa"] = np.nan
        lab = reference.dilation.set_index(["gradation", "normal_stress_kpa"])
        at = (cell["gradation"], float(cell["normal_stress_kpa"]))
        cell["lab_max_compression_mm"] = (
            float(lab.loc[at, "max_compression_mm"]) if at in lab.index else np.nan
        )
        cell["peak_error"] = cell["peak_kpa_mean"] / cell["eq1_peak_kpa"] - 1.0
        cells.append(cell)
    return pd.DataFrame(cells)


def gather_rows(runs, smoothing_records, box_width):
    """``runs``: [(labels {method, gradation, normal_stress_kpa, replicate}, path)]."""
    rows = []
    for labels, path in runs:
        with xr.open_dataset(path) as ds:
            rows.append({**labels, **run_row(ds.load(), smoothing_records, box_width)})
    return pd.DataFrame(rows)


def select_density(rows, laboratory_compression_mm):
    """The preparation calibration: per swept dry density the replicate means of porosity
    and largest compression, and the density whose mean compression is nearest the
    laboratory's (the absolute difference in mm is the criterion). Returns (table, choice)."""
    table = (
        rows.groupby("dry_density")
        .agg(
            replicates=("replicate", "size"),
            porosity=("porosity", "mean"),
            max_compression_mm=("max_compression_mm", "mean"),
            max_compression_mm_sd=("max_compression_mm", "std"),
            peak_kpa=("peak_kpa", "mean"),
            final_dilation_mm=("final_dilation_mm", "mean"),
        )
        .reset_index()
    )
    table["laboratory_max_compression_mm"] = laboratory_compression_mm
    table["compression_error_mm"] = table["max_compression_mm"] - laboratory_compression_mm
    best = table.loc[table["compression_error_mm"].abs().idxmin()]
    compresses = bool((table["max_compression_mm"] > 0.0).any())
    choice = {
        # with no swept density compressing at all there is nothing to calibrate on
        "calibrated": compresses,
        "dry_density": float(best["dry_density"]),
        "porosity": float(best["porosity"]),
        "max_compression_mm": float(best["max_compression_mm"]),
        "laboratory_max_compression_mm": float(laboratory_compression_mm),
        "criterion": "nearest mean largest compression to the laboratory's (sweep point)",
        "label": "calibrated preparation: a departure from the study's 1500 kg/m3",
    }
    if not compresses:
        choice["reason"] = (
            f"no swept density compresses (densities {sorted(table['dry_density'].tolist())}):"
            " widen preparation_calibration.dry_densities"
        )
    return table, choice
