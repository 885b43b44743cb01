"""Snakemake wrapper: the study's conclusions tested against this campaign."""

import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake global)

import pandas as pd  # noqa: E402

from rockshear.analysis.findings import findings  # noqa: E402
from rockshear.analysis.lab import reference_for  # noqa: E402
from rockshear.store.io import write_table  # noqa: E402

sm = snakemake  # noqa: F821
table = findings(
    pd.read_csv(sm.input.strength),
    pd.read_csv(sm.input.fits),
    pd.read_csv(sm.input.dilation),
    pd.read_csv(sm.input.calibration),
    reference_for(
        sm.input.study,
        getattr(sm.input, "curves", None),
        sm.params.options["analysis"],
        sm.params.options["box_width"],
    ),
    sm.params.gradation_order,
)
write_table(table, sm.output[0])
print(table.to_string(), file=sys.stderr)
