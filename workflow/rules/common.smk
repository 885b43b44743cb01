# Config validation, the campaign's target lists and config slices: Python helpers only.
from rockshear.config import validate as validate_config
from rockshear.provenance import engine_version

# fills the schema's defaults (workflow/schemas/config.schema.yaml) and fails with the key
# path and the allowed values before any job starts
validate_config(config)

# the physics code's version: a change to the engine reruns every simulation, visibly
ENGINE_VERSION = engine_version()

CAMPAIGN_DATASET = "results/datasets/campaign.nc"
CALIBRATION_DATASET = "results/datasets/calibration.nc"


wildcard_constraints:
    gradation="[A-Za-z0-9_]+",
    sigma="[0-9.]+",
    seed="[0-9]+",
    stiffness="[0-9.e+-]+",


def stiffness_label(value):
    """1e8 -> '1e8', 5e7 -> '5e7', 2.5e8 -> '2.5e8' (readable folder names)."""
    mantissa, exponent = f"{float(value):e}".split("e")
    return f"{float(mantissa):g}e{int(exponent)}"


def stress_label(value):
    return f"{float(value):g}"


def replicate_seeds():
    return list(range(1, config["campaign"]["replicates"] + 1))


def specimen_file(gradation, seed):
    return f"results/specimens/{gradation}/seed{seed}.nc"


def campaign_runs():
    return expand(
        "results/runs/campaign/{gradation}/{sigma}kPa/seed{seed}.nc",
        gradation=config["campaign"]["gradations"],
        sigma=[stress_label(s) for s in config["test"]["normal_stresses_kpa"]],
        seed=replicate_seeds(),
    )


def calibration_runs():
    return expand(
        "results/runs/calibration/k{stiffness}/{sigma}kPa/seed{seed}.nc",
        stiffness=[stiffness_label(k) for k in config["calibration"]["stiffnesses"]],
        sigma=[stress_label(s) for s in config["test"]["normal_stresses_kpa"]],
        seed=replicate_seeds(),
    )


def all_specimens():
    gradations = set(config["campaign"]["gradations"]) | {
        config["calibration"]["gradation"]
    }
    return [specimen_file(g, s) for g in sorted(gradations) for s in replicate_seeds()]


def campaign_stiffness_input(wildcards):
    """With stiffness 'calibrated' the campaign waits for the calibration's choice."""
    if config["campaign"]["stiffness"] == "calibrated":
        return "results/calibration/selected.yaml"
    return []


def campaign_stiffness():
    value = config["campaign"]["stiffness"]
    return value if value != "calibrated" else "calibrated"


def shear_test_slice():
    """What a shear run depends on (snapshots and output interval included)."""
    return {
        "test": config["test"],
        "contact": config["contact"],
        "engine": config["engine"],
        "box": config["specimen"]["box"],
        "solid_density": config["specimen"]["solid_density"],
    }


def specimen_slice(wildcards):
    return {
        "gradation": {wildcards.gradation: config["gradations"][wildcards.gradation]},
        "specimen": config["specimen"],
        "templates": config["templates"],
        "contact": config["contact"],
        "engine": config["engine"],
    }
