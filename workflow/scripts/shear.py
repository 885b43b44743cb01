"""One direct shear test (see rules/shear.smk, rules/calibration.smk).

A checkpoint left by a killed run (next to the output) is resumed when its parameters match.
Outside Snakemake: ``rockshear shear`` does the same from a whole config file.
"""

import sys

import yaml

from rockshear.pipeline.config import validate
from rockshear.pipeline.stages import config_from_shear_slice
from rockshear.runs import run_direct_shear


def main(
    part,
    specimen,
    normal_stress_kpa,
    stiffness,
    output,
    checkpoint_minutes=None,
    selected_stiffness=None,
    stream=None,
    threads=1,
):
    """``part``: the shear slice (stages.shear_slice); ``stiffness`` a number or
    "calibrated" (then read from ``selected_stiffness``); ``threads`` the job's cores."""
    config = validate(
        config_from_shear_slice(part, checkpoint_minutes),
        check_consistency=False,  # a slice: the whole config was checked when the workflow loaded
    )
    config["engine"]["threads"] = int(threads)
    if stiffness == "calibrated":
        with open(selected_stiffness) as f:
            stiffness = float(yaml.safe_load(f)["stiffness"])
    return run_direct_shear(
        config,
        specimen,
        normal_stress_kpa,
        float(stiffness),
        output,
        resume=True,
        stream=stream,
        overwrite=True,  # Snakemake removes outputs it reruns; a leftover is replaced
    )


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "a", buffering=1)
    main(
        sm.params.config,
        sm.input.specimen,
        sm.params.normal_stress_kpa,
        sm.params.stiffness,
        sm.output[0],
        # a runtime setting: read from the workflow's config, so it triggers no rerun
        checkpoint_minutes=sm.config["test"]["checkpoint_minutes"],
        selected_stiffness=getattr(sm.input, "selected_stiffness", None) or None,
        stream=sys.stderr,
        # the rule's threads (engine.threads, or fewer when --cores is smaller): a runtime
        # setting, not in the slice, so it triggers no rerun
        threads=sm.threads,
    )
