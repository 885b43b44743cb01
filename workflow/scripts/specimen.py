"""One specimen from the config slice in params (see rules/specimen.smk).

Outside Snakemake: ``rockshear specimen`` does the same from a whole config file.
"""

import sys

from rockshear.pipeline.config import validate
from rockshear.pipeline.stages import config_from_specimen_slice
from rockshear.runs import make_specimen


def main(part, gradation, seed, output, stream=None):
    """``part``: the specimen slice (stages.specimen_slice)."""
    config = validate(
        config_from_specimen_slice(part),
        check_consistency=False,  # a slice: the whole config was checked when the workflow loaded
    )
    return make_specimen(config, gradation, int(seed), output, stream, overwrite=True)


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(sm.params.config, sm.wildcards.gradation, sm.wildcards.seed, sm.output[0], sys.stderr)
