"""Gather run files into a dataset (see rules/aggregate.smk).

The labels of each run come from params (pipeline/stages.py), in the order of the inputs.
"""

import sys

from rockshear.analysis.aggregate import gather, strain_grid
from rockshear.store.io import write_atomically


def main(runs, labels, dims, grid, output):
    """``runs``: run files; ``labels``: one {dim: value} per run; ``grid``: stages.grid_slice."""
    if len(runs) != len(labels):
        raise ValueError(f"{len(runs)} run files but {len(labels)} labels")
    dataset = gather(
        list(zip(labels, runs, strict=True)),
        dims,
        strain_grid(grid["max_shear_strain"], grid["interval"]),
    )
    write_atomically(dataset, output)
    print(f"gathered {len(runs)} runs into {output}: {dict(dataset.sizes)}", file=sys.stderr)
    return dataset


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(list(sm.input.runs), sm.params.labels, sm.params.dims, sm.params.grid, sm.output[0])
