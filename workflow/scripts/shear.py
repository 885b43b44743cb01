"""Snakemake wrapper: one direct shear test (see rules/shear.smk, rules/calibration.smk).

A checkpoint left by a killed run (next to the output) is resumed when its parameters match.
"""

import sys

sys.stderr = open(snakemake.log[0], "a", buffering=1)  # noqa: F821 (snakemake global)

import os  # noqa: E402

import yaml  # noqa: E402

from rockshear.pipeline.config import validate  # noqa: E402
from rockshear.runs import run_direct_shear  # noqa: E402

sm = snakemake  # noqa: F821
part = sm.params.config
config = validate(
    {
        "test": part["test"],
        "contact": part["contact"],
        "engine": part["engine"],
        "specimen": {"box": part["box"], "solid_density": part["solid_density"]},
    },
    check_consistency=False,  # a slice: the whole config was checked when the workflow loaded
)
# fault injection for the workflow's own tests (keep-going, cluster retries): runs whose
# output path contains one of these comma-separated strings fail on purpose
for marker in filter(None, os.environ.get("ROCKSHEAR_INJECT_FAILURE", "").split(",")):
    if marker in sm.output[0]:
        raise RuntimeError(f"injected failure for {sm.output[0]} (ROCKSHEAR_INJECT_FAILURE)")

stiffness = sm.params.stiffness
if stiffness == "calibrated":
    with open(sm.input.selected_stiffness) as f:
        stiffness = float(yaml.safe_load(f)["stiffness"])
run_direct_shear(
    config,
    sm.input.specimen,
    sm.params.normal_stress_kpa,
    float(stiffness),
    sm.output[0],
    resume=True,
    stream=sys.stderr,
)
