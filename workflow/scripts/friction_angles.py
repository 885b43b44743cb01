"""Snakemake wrapper: the trend of the apparent friction angle with normal stress."""

import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake global)

import pandas as pd  # noqa: E402

from rockshear.analysis.strength import friction_angle_trend  # noqa: E402
from rockshear.store.io import write_table  # noqa: E402

sm = snakemake  # noqa: F821
trend = friction_angle_trend(pd.read_csv(sm.input.strength), pd.read_csv(sm.input.fits))
write_table(trend, sm.output[0])
print(trend.to_string(), file=sys.stderr)
