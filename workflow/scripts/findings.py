"""The study's conclusions tested against this campaign (see rules/analysis.smk).

Outside Snakemake: ``main(tables, study, curves, options, gradation_order, output)``.
"""

import sys

import pandas as pd

from rockshear.analysis.findings import findings
from rockshear.analysis.lab import reference_for
from rockshear.store.io import write_table


def main(tables, study, curves, options, gradation_order, output, stream=sys.stderr):
    """``tables``: {strength, fits, dilation, calibration: file}; ``study``, ``curves``: the
    laboratory files (``curves`` None without measured curves); ``options``: the analysis
    slice; ``gradation_order``: the gradations from fine to coarse."""
    table = findings(
        pd.read_csv(tables["strength"]),
        pd.read_csv(tables["fits"]),
        pd.read_csv(tables["dilation"]),
        pd.read_csv(tables["calibration"]),
        reference_for(study, curves, options["analysis"], options["box_width"]),
        gradation_order,
    )
    write_table(table, output)
    print(table.to_string(), file=stream)
    return table


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(
        {key: getattr(sm.input, key) for key in ("strength", "fits", "dilation", "calibration")},
        sm.input.study,
        getattr(sm.input, "curves", None),
        sm.params.options,
        sm.params.gradation_order,
        sm.output[0],
    )
