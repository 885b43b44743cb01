"""The preparation study's table and figure from its run files (see rules/studies.smk).

Outside Snakemake: ``main(runs, study_reference, options, table, rows, png, pdf)``.
"""

import sys

from rockshear.analysis.lab import read_study_reference
from rockshear.analysis.preparation import gather_rows, preparation_table
from rockshear.figures.preparation import preparation_figure
from rockshear.store.io import save_figure, write_table


def main(runs, study_reference, options, table_path, rows_path, png, pdf, stream=sys.stderr):
    """``runs``: [(labels, run file)]; ``options``: the analysis slice."""
    analysis = options["analysis"]
    rows = gather_rows(runs, analysis["smoothing_records"], options["box_width"])
    table = preparation_table(rows, read_study_reference(study_reference))
    write_table(rows, rows_path)
    write_table(table, table_path)
    figure = preparation_figure(table)
    save_figure(figure, png)
    save_figure(figure, pdf)
    print(table.to_string(), file=stream)
    return table


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(
        list(zip(sm.params.labels, sm.input.runs, strict=True)),
        sm.input.study,
        sm.params.options,
        sm.output.table,
        sm.output.rows,
        sm.output.png,
        sm.output.pdf,
    )
