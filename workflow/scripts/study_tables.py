"""The study's tables 1 (gradations) and 2 (micro parameters) (see rules/analysis.smk).

Outside Snakemake: ``main(specimens, gradations, specimen, contact, stiffness, table1, table2)``.
"""

import sys

import xarray as xr

from rockshear.analysis.tables import gradation_table, micro_parameter_table
from rockshear.store.io import write_table


def main(specimens, gradations, specimen, contact, stiffness, table1, table2):
    """``specimens``: one specimen file per gradation; ``gradations``, ``specimen``,
    ``contact``: those config sections; ``stiffness``: campaign.stiffness."""
    records = []
    for path in specimens:
        with xr.open_dataset(path) as ds:
            records.append(dict(ds.attrs))
    gradation_rows = gradation_table(gradations, records, specimen["box"])
    micro_rows = micro_parameter_table(contact, stiffness, specimen)
    write_table(gradation_rows, table1)
    write_table(micro_rows, table2)
    return gradation_rows, micro_rows


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(
        list(sm.input.specimens),
        sm.params.gradations,
        sm.params.specimen,
        sm.params.contact,
        sm.params.stiffness,
        sm.output.table1,
        sm.output.table2,
    )
