"""The trend of the apparent friction angle with normal stress (see rules/analysis.smk).

Outside Snakemake: ``main(strength, fits, output)``.
"""

import sys

import pandas as pd

from rockshear.analysis.strength import friction_angle_trend
from rockshear.store.io import write_table


def main(strength, fits, output, stream=sys.stderr):
    """``strength``, ``fits``: the strength and envelope tables' files."""
    trend = friction_angle_trend(pd.read_csv(strength), pd.read_csv(fits))
    write_table(trend, output)
    print(trend.to_string(), file=stream)
    return trend


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(sm.input.strength, sm.input.fits, sm.output[0])
