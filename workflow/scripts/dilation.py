"""Maximum compression, critical shear strain, peak dilation angle (see rules/analysis.smk).

Outside Snakemake: ``main(campaign, options, output)``.
"""

import sys

import xarray as xr

from rockshear.analysis.strength import dilation_table
from rockshear.store.io import write_table


def main(campaign, options, output, stream=sys.stderr):
    """``campaign``: the campaign dataset's file; ``options``: the analysis slice."""
    with xr.open_dataset(campaign) as dataset:
        table = dilation_table(
            dataset, options["analysis"]["smoothing_records"], options["box_width"]
        )
    write_table(table, output)
    print(table.to_string(), file=stream)
    return table


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(sm.input[0], sm.params.options, sm.output[0])
