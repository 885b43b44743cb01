"""Peak and residual strength and apparent friction angle per run (see rules/analysis.smk).

Outside Snakemake: ``main(campaign, options, output)``.
"""

import sys

import xarray as xr

from rockshear.analysis.aggregate import marked_strength_table
from rockshear.store.io import write_table


def main(campaign, options, output, stream=sys.stderr):
    """``campaign``: the campaign dataset's file; ``options``: the analysis slice."""
    analysis = options["analysis"]
    with xr.open_dataset(campaign) as dataset:
        # failed runs are marked (quality column), and left out with analysis.exclude_failed
        table = marked_strength_table(dataset, analysis, analysis["exclude_failed"])
    write_table(table, output)
    print(table.to_string(), file=stream)
    return table


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(sm.input[0], sm.params.options, sm.output[0])
