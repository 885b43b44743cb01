"""Snakemake wrapper: peak and residual strength and apparent friction angle per run."""

import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake global)

import xarray as xr  # noqa: E402

from rockshear.analysis.aggregate import with_quality  # noqa: E402
from rockshear.analysis.strength import strength_table  # noqa: E402
from rockshear.store.io import write_table  # noqa: E402

sm = snakemake  # noqa: F821
options = sm.params.options["analysis"]
with xr.open_dataset(sm.input[0]) as campaign:
    table = strength_table(
        campaign, options["smoothing_records"], options["residual_strain_window"]
    )
    # failed runs are marked (quality column), and left out with analysis.exclude_failed
    table = with_quality(table, campaign, options["exclude_failed"])
write_table(table, sm.output[0])
print(table.to_string(), file=sys.stderr)
