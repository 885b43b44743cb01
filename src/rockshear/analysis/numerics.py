"""Numerical settings against a reference: does a larger time step or a faster shear change
the replicate means by more than the seeds scatter?

``runs`` has one row per run: gradation, normal_stress_kpa, seed, time_step_safety,
shear_velocity, the MEASURES, energy_balance_error, steps, ``consolidation_converged`` (the
specimen came to rest under the plate before shearing) and ``wedged`` (the run failed the
base load gate). Seeds wedged at either setting are left out of that comparison: a wedge is
a different realisation of the box, not an effect of the numerics."""

import pandas as pd

from .intervals import half_width

MEASURES = ("peak_kpa", "max_compression_mm", "strain_at_max_compression", "final_dilation_mm")
# the measures a setting must keep, and their names in the table
JUDGED = {"peak_kpa": "peak", "max_compression_mm": "compression", "final_dilation_mm": "dilation"}
ENERGY_LIMIT = 0.01


def compare_settings(runs, reference):
    """Per gradation, stress and setting: the change of each mean against the reference
    setting over the seeds unwedged at both, with the paired 95 % interval and the
    reference's seed-to-seed 95 % interval of the mean. A setting keeps the answers when
    every change is inside that interval, its energy balance error stays under ENERGY_LIMIT
    and every one of its consolidations converged: a packing that never comes to rest under
    a constant plate at a longer step is ringing at the edge of the scheme's stability.
    Each judged measure's own verdict is ``{measure}_within`` (the rate study's criterion
    is the peak's and the compression's alone), and ``failed`` names every check that
    failed."""
    keys = ["gradation", "normal_stress_kpa"]
    settings = ["time_step_safety", "shear_velocity"]
    rows = []
    for key, group in runs.groupby(keys):
        base = group[
            (group.time_step_safety == reference[0]) & (group.shear_velocity == reference[1])
        ].set_index("seed")
        for setting, other in group.groupby(settings):
            other = other.set_index("seed")
            seeds = [s for s in other.index if s in base.index]
            clean = [s for s in seeds if not (base.wedged[s] or other.wedged[s])]
            row = dict(zip(keys + settings, (*key, *setting), strict=True))
            row.update(seeds=len(seeds), unwedged=len(clean))
            row["energy_balance_error_max"] = float(other.energy_balance_error.max())
            row["steps_ratio"] = float(other.steps.mean() / base.steps.mean())
            row["consolidated"] = int(other.consolidation_converged.astype(bool).sum())
            for m in MEASURES:
                a, b = base.loc[clean, m], other.loc[clean, m]
                row[f"{m}_reference"] = float(a.mean())
                row[f"{m}_mean"] = float(b.mean())
                row[f"{m}_change"] = float(b.mean() - a.mean())
                row[f"{m}_paired_ci95"] = half_width(b.values - a.values)
                row[f"{m}_reference_ci95"] = half_width(a.values)
                if m in JUDGED:
                    bound = row[f"{m}_reference_ci95"]
                    row[f"{m}_within"] = bool(bound == bound and abs(row[f"{m}_change"]) <= bound)
            checks = {name: row[f"{m}_within"] for m, name in JUDGED.items()}
            checks["energy"] = row["energy_balance_error_max"] < ENERGY_LIMIT
            checks["rest"] = row["consolidated"] == len(other)
            row["failed"] = ", ".join(name for name, ok in checks.items() if not ok)
            row["keeps_answers"] = not row["failed"]
            rows.append(row)
    return pd.DataFrame(rows)


def markdown_table(table):
    lines = [
        "| gradation | sigma_n (kPa) | safety | v (m/s) | seeds (unwedged) | steps | peak (kPa) "
        "| change ± paired 95 % | reference 95 % | compression (mm) "
        "| dilation at end (mm) (change, reference 95 %) "
        "| energy error | consolidated | keeps |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in table.itertuples():
        lines.append(
            f"| {r.gradation} | {r.normal_stress_kpa:g} | {r.time_step_safety:g} "
            f"| {r.shear_velocity:g} | {r.seeds} ({r.unwedged}) | {r.steps_ratio:.2f}x "
            f"| {r.peak_kpa_mean:.0f} | {r.peak_kpa_change:+.0f} ± {r.peak_kpa_paired_ci95:.0f} "
            f"| ± {r.peak_kpa_reference_ci95:.0f} | {r.max_compression_mm_mean:.2f} "
            f"| {r.final_dilation_mm_mean:.1f} ({r.final_dilation_mm_change:+.1f}, "
            f"± {r.final_dilation_mm_reference_ci95:.1f}) "
            f"| {r.energy_balance_error_max:.1e} | {r.consolidated} of {r.seeds} "
            f"| {'yes' if r.keeps_answers else f'no ({r.failed})'} |"
        )
    return "\n".join(lines)
