"""Snakemake wrapper: gather run files into a dataset (see rules/aggregate.smk)."""

import re
import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake global)

from rockshear.analysis.aggregate import gather, strain_grid  # noqa: E402
from rockshear.store.io import write_atomically  # noqa: E402

sm = snakemake  # noqa: F821
# the run paths are literal: .../{gradation or k<stiffness>}/{sigma}kPa/seed{seed}.nc
PATTERN = re.compile(
    r"/(?:k(?P<stiffness>[^/]+)|(?P<gradation>[^/]+))/(?P<sigma>[^/]+)kPa/seed(?P<seed>\d+)\.nc$"
)
runs = []
for path in sm.input.runs:
    m = PATTERN.search(path)
    labels = {"normal_stress": float(m["sigma"]), "replicate": int(m["seed"])}
    if "stiffness" in sm.params.dims:
        labels["stiffness"] = float(m["stiffness"])
    else:
        labels["gradation"] = m["gradation"]
    runs.append((labels, path))
grid = strain_grid(sm.params.grid["max_shear_strain"], sm.params.grid["interval"])
dataset = gather(runs, sm.params.dims, grid)
write_atomically(dataset, sm.output[0])
print(f"gathered {len(runs)} runs into {sm.output[0]}: {dict(dataset.sizes)}", file=sys.stderr)
