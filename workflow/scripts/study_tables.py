"""Snakemake wrapper: the study's tables 1 (gradations) and 2 (micro parameters)."""

import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake global)

import xarray as xr  # noqa: E402

from rockshear.analysis.tables import gradation_table, micro_parameter_table  # noqa: E402
from rockshear.store.io import write_table  # noqa: E402

sm = snakemake  # noqa: F821
specimens = []
for path in sm.input.specimens:
    with xr.open_dataset(path) as ds:
        specimens.append(dict(ds.attrs))
write_table(
    gradation_table(sm.params.gradations, specimens, sm.params.specimen["box"]), sm.output.table1
)
write_table(
    micro_parameter_table(sm.params.contact, sm.params.stiffness, sm.params.specimen),
    sm.output.table2,
)
