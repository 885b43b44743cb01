"""The seed-to-seed scatter of the peak and the seeds a ±band needs (see rules/analysis.smk).

Every run counts here, failed or not, whatever ``analysis.exclude_failed`` says: the table
gives the scatter of all runs and of the passing ones, and the share that pass.
Outside Snakemake: ``main(campaign, options, output)``.
"""

import sys

import xarray as xr

from rockshear.analysis.aggregate import marked_strength_table
from rockshear.analysis.replicates import replicate_scatter
from rockshear.store.io import write_table


def main(campaign, options, output, stream=sys.stderr):
    """``campaign``: the campaign dataset's file; ``options``: the analysis slice."""
    analysis = options["analysis"]
    with xr.open_dataset(campaign) as dataset:
        runs = marked_strength_table(dataset, analysis, exclude_failed=False)
    table = replicate_scatter(runs, analysis["replicate_band"])
    write_table(table, output)
    print(table.to_string(), file=stream)
    return table


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(sm.input[0], sm.params.options, sm.output[0])
