"""Snakemake wrapper: one specimen from the config slice in params (see rules/specimen.smk)."""

import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake global)

from rockshear.pipeline.config import validate  # noqa: E402
from rockshear.runs import make_specimen  # noqa: E402

sm = snakemake  # noqa: F821
part = sm.params.config
config = validate(
    {
        "gradations": part["gradation"],
        "specimen": part["specimen"],
        "templates": part["templates"],
        "contact": part["contact"],
        "engine": part["engine"],
    },
    check_consistency=False,  # a slice: the whole config was checked when the workflow loaded
)
make_specimen(config, sm.wildcards.gradation, int(sm.wildcards.seed), sm.output[0], sys.stderr)
