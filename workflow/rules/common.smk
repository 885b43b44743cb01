# Config validation, the campaign's target lists and config slices: Python helpers only.
import os

from rockshear.pipeline.config import validate as validate_config
from rockshear.store.provenance import analysis_version, engine_version
from rockshear.pipeline import resources as job_resources

# fills the schema's defaults (src/rockshear/pipeline/data/config.schema.yaml) and fails with the key
# path and the allowed values before any job starts
validate_config(config)

# the physics code's version: a change to the engine reruns every simulation, visibly
ENGINE_VERSION = engine_version()
# the analysis and figure code's version: a change reruns the analysis, figures and VTK
ANALYSIS_VERSION = analysis_version()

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


# resources of the simulation jobs from the size of their run (src/rockshear/pipeline/resources.py):
# runtime (minutes) = 2 x attempt x (30 s + clumps x steps / measured throughput), memory
# from the clump count; a retry asks for twice, three times, ... as much
def job_runtime(kind):
    def runtime(wildcards, attempt):
        return job_resources.runtime_minutes(config, kind, wildcards, attempt)

    return runtime


def job_mem_mb(kind):
    def memory(wildcards, attempt):
        return job_resources.mem_mb(config, kind, wildcards, attempt)

    return memory


# --- analysis, figures and VTK (rules/analysis.smk, figures.smk, vtk.smk) ---
TABLES = "results/tables"


def shipped_file(path):
    """A path from the config: in the working directory, else shipped with the workflow."""
    if os.path.isabs(path) or os.path.exists(path):
        return path
    return os.path.join(workflow.basedir, path)


def lab_inputs(wildcards=None):
    """The laboratory reference files: the study's values, and the user's curves if set."""
    files = {"study": shipped_file(config["analysis"]["lab_reference"])}
    if config["analysis"]["lab_curves"]:
        files["curves"] = config["analysis"]["lab_curves"]
    return files


def analysis_params():
    return {
        "analysis": config["analysis"],
        "box_width": config["specimen"]["box"]["width"],
        "code_version": ANALYSIS_VERSION,
    }


# figs 8, 13-15 show one run (figures.snapshot_* in the config)
FIGURES = "results/figures"


def snapshot_run():
    figures = config["figures"]
    gradation = figures["snapshot_gradation"] or config["campaign"]["gradations"][0]
    stress = figures["snapshot_normal_stress_kpa"] or min(
        config["test"]["normal_stresses_kpa"]
    )
    return f"results/runs/campaign/{gradation}/{stress_label(stress)}kPa/seed1.nc"


SNAPSHOT_RUN = snapshot_run()


def figure_params(name):
    return {
        "figure": name,
        "dpi": config["figures"]["dpi"],
        "lab": analysis_params(),
        "calibration_gradation": config["calibration"]["gradation"],
        "code_version": ANALYSIS_VERSION,
    }


def figure_files(name, stem, category):
    return {
        "png": report(
            f"{FIGURES}/{name}_{stem}.png",
            category=category,
            caption=f"../report/{name}.rst",
        ),
        "pdf": f"{FIGURES}/{name}_{stem}.pdf",
    }


def vtk_folders():
    return [
        run.replace("results/runs/", "results/vtk/").removesuffix(".nc")
        for run in campaign_runs()
    ]
