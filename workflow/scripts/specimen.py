"""One specimen from the config slice in params (see rules/specimen.smk).

Outside Snakemake: ``rockshear specimen`` does the same from a whole config file.
"""

import sys

import yaml

from rockshear.pipeline.config import validate
from rockshear.pipeline.stages import config_from_specimen_slice
from rockshear.runs import make_specimen


def main(part, gradation, seed, output, stream=None, calibrated_density=None, threads=1):
    """``part``: the specimen slice (stages.specimen_slice); with ``specimen.dry_density:
    calibrated`` the density and the preparation method are read from
    ``calibrated_density`` (the preparation calibration's choice: a density found with one
    method holds for that method); ``threads`` the job's cores."""
    config = validate(
        config_from_specimen_slice(part),
        check_consistency=False,  # a slice: the whole config was checked when the workflow loaded
    )
    config["engine"]["threads"] = int(threads)  # a runtime setting, not in the slice
    if config["specimen"]["dry_density"] == "calibrated":
        with open(calibrated_density) as f:
            choice = yaml.safe_load(f)
        if not choice.get("calibrated", True):
            raise ValueError(
                f"specimen.dry_density: calibrated: {calibrated_density}: {choice['reason']}"
            )
        config["specimen"]["dry_density"] = float(choice["dry_density"])
        config["specimen"]["method"] = choice.get("method", config["specimen"]["method"])
        config["specimen"]["density_source"] = f"calibrated ({calibrated_density})"
    return make_specimen(config, gradation, int(seed), output, stream, overwrite=True)


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(
        sm.params.config,
        # the preparation calibration's jobs have no gradation wildcard: the slice has one
        getattr(sm.wildcards, "gradation", None) or next(iter(sm.params.config["gradation"])),
        sm.wildcards.seed,
        sm.output[0],
        sys.stderr,
        getattr(sm.input, "calibrated_density", None) or None,
        threads=sm.threads,
    )
