"""Confidence intervals of a replicate mean (Student's t), and the replicates a band needs.

The specimens are chaotic: each seed is one realisation, and a campaign's answer is the
mean over its seeds. Its precision is the half-width of the 95 % interval of that mean,
t(n - 1) s / sqrt(n), so the replicates a relative band needs follow from the seeds'
coefficient of variation s / mean."""

import numpy as np
from scipy import stats

LEVEL = 0.95
MOST_SEEDS = 10_000  # a band that needs more is reported as needing more than this


def half_width(values, level=LEVEL):
    """Half-width of the ``level`` confidence interval of the mean of ``values`` (NaN for
    fewer than two finite values)."""
    values = np.asarray(values, float)
    values = values[np.isfinite(values)]
    if values.size < 2:
        return np.nan
    t = stats.t.ppf(0.5 + level / 2, values.size - 1)
    return float(t * values.std(ddof=1) / np.sqrt(values.size))


def seeds_for_band(cv, band, level=LEVEL):
    """The fewest seeds n >= 2 whose ``level`` interval of the mean lies within ±``band`` of
    it, for seeds scattering with coefficient of variation ``cv``:
    t(n - 1) cv / sqrt(n) <= band. NaN when cv is unknown; MOST_SEEDS + 1 when even
    MOST_SEEDS would not do."""
    if not np.isfinite(cv):
        return np.nan
    n = np.arange(2, MOST_SEEDS + 1)
    within = stats.t.ppf(0.5 + level / 2, n - 1) * abs(cv) / np.sqrt(n) <= band
    return int(n[within][0]) if within.any() else MOST_SEEDS + 1
