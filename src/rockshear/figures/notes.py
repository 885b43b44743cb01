"""Notes stamped on figures: a campaign sheared too fast to be quasi-static is a smoke test.

The inertial number I = gamma_dot d_mean sqrt(rho_s / sigma_n) of a run must stay below
1e-3 for the shearing to be quasi-static; above it the curves show the rate, not the
material, and the figures say so on their face.
"""

import numpy as np

QUASI_STATIC_LIMIT = 1e-3
SMOKE_TEST = "smoke test, not results"


def largest_inertial_number(*datasets):
    """The largest inertial number of run files (attribute) or gathered datasets (variable)."""
    values = []
    for ds in datasets:
        if ds is None:
            continue
        if "inertial_number" in getattr(ds, "data_vars", {}):
            values.append(np.nanmax(np.asarray(ds["inertial_number"].values, dtype=float)))
        elif "inertial_number" in ds.attrs:
            values.append(float(ds.attrs["inertial_number"]))
    values = [v for v in values if np.isfinite(v)]
    return max(values) if values else np.nan


def mark_smoke_test(fig, inertial_number, limit=QUASI_STATIC_LIMIT):
    """Stamp "smoke test, not results" on ``fig`` when ``inertial_number`` > ``limit``;
    returns whether it did."""
    if not np.isfinite(inertial_number) or inertial_number <= limit:
        return False
    fig.text(
        0.5,
        0.5,
        SMOKE_TEST,
        ha="center",
        va="center",
        rotation=25,
        fontsize=28,
        color="0.5",
        alpha=0.25,
        zorder=10,
    )
    note = f"{SMOKE_TEST}: inertial number {inertial_number:.2g} > {limit:g} (not quasi-static)"
    # a figure-wide x label: constrained layout keeps room for it below the axes; a note
    # already there (the failed runs') stays, this one goes on a line of its own
    existing = fig.get_supxlabel()
    fig.supxlabel(f"{existing}\n{note}" if existing else note, fontsize=7, color="0.2")
    return True
