"""The seed-to-seed scatter of the peak, and the seeds a ±band of the mean peak needs.

Per gradation and normal stress, from the strength table (one row per run): the runs, the
mean peak, its standard deviation and coefficient of variation, the half-width of the 95 %
interval of the mean (absolute and relative), and the seeds a ±``band`` interval would need
at that scatter. The same again over the runs that pass every quality gate, for a campaign
analysed with ``analysis.exclude_failed``: there the seeds needed are divided by the share
of runs that pass, since a failed run is a seed spent. Per gradation, the largest count over
its stresses is what ``campaign.replicates`` would have to be (unknown while any stress has
fewer than two runs, or two passing runs, to measure the scatter with)."""

import numpy as np
import pandas as pd

from .intervals import half_width, seeds_for_band

KEYS = ["gradation", "normal_stress_kpa"]


def _scatter(peaks, band):
    peaks = np.asarray(peaks, float)
    mean = float(peaks.mean()) if peaks.size else np.nan
    sd = float(peaks.std(ddof=1)) if peaks.size > 1 else np.nan
    cv = sd / mean if peaks.size > 1 and mean else np.nan
    ci95 = half_width(peaks)
    return {
        "runs": int(peaks.size),
        "mean_kpa": mean,
        "sd_kpa": sd,
        "cv": cv,
        "ci95_kpa": ci95,
        "ci95_relative": ci95 / mean if mean else np.nan,
        "seeds_for_band": seeds_for_band(cv, band),
    }


def replicate_scatter(strength, band=0.10):
    """The scatter table of a strength table (columns gradation, normal_stress_kpa, peak_kpa,
    quality); ``band`` the relative half-width aimed at (0.10: ±10 %)."""
    rows = []
    for key, group in strength.groupby(KEYS, sort=True):
        row = dict(zip(KEYS, key, strict=True), band=band)
        row.update(_scatter(group["peak_kpa"], band))
        passed = group[group["quality"] == "passed"]["peak_kpa"]
        row.update({f"passed_{k}": v for k, v in _scatter(passed, band).items()})
        share = row["passed_runs"] / row["runs"]
        row["passed_share"] = share
        row["seeds_for_band_excluding_failed"] = (
            int(np.ceil(row["passed_seeds_for_band"] / share))
            if share > 0 and np.isfinite(row["passed_seeds_for_band"])
            else np.nan
        )
        rows.append(row)
    table = pd.DataFrame(rows)
    for column in ("seeds_for_band", "seeds_for_band_excluding_failed"):
        # unknown (NaN) when any of the gradation's stresses lacks two runs to scatter
        table[f"gradation_{column}"] = table.groupby("gradation")[column].transform(
            lambda counts: counts.max(skipna=False)
        )
    return table
