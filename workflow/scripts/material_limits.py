"""The clump set's porosity limits and the target's place among them (rules/studies.smk).

Outside Snakemake: ``main(specimens, runs, target_porosity, band_diameters, output)``.
"""

import sys

from rockshear.analysis.limits import limits_table
from rockshear.store.io import write_table


def main(specimens, runs, target_porosity, band_diameters, output, stream=sys.stderr):
    """``specimens``, ``runs``: [(labels, file)] (pipeline.stages.limit_specimens,
    critical_state_runs)."""
    table = limits_table(specimens, runs, target_porosity, band_diameters)
    write_table(table, output)
    print(table.to_string(), file=stream)
    return table


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(
        list(zip(sm.params.specimen_labels, sm.input.specimens, strict=True)),
        list(zip(sm.params.run_labels, sm.input.runs, strict=True)),
        sm.params.target_porosity,
        sm.params.band_diameters,
        sm.output[0],
    )
