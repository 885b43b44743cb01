"""Snakemake wrapper: one direct shear test (see rules/shear.smk, rules/calibration.smk).

A checkpoint left by a killed run (next to the output) is resumed when its parameters match.
"""

import sys

sys.stderr = open(snakemake.log[0], "a", buffering=1)  # noqa: F821 (snakemake global)

import yaml  # noqa: E402

from rockshear.config import validate  # noqa: E402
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
