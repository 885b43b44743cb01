# Config validation, the campaign's target lists and config slices: Python helpers only.
import os
import sys
import importlib.resources

from snakemake.logging import logger

from rockshear.pipeline.config import ConfigError, validate as validate_config
from rockshear.pipeline import resources as job_resources
from rockshear.pipeline import report_check, stages
from rockshear.store.provenance import analysis_version, engine_version

# fills the schema's defaults (src/rockshear/pipeline/data/config.schema.yaml) and fails with the key
# path and the allowed values before any job starts, naming the config file(s) given
try:
    validate_config(config)
except ConfigError as error:
    raise ConfigError(
        f"config ({', '.join(map(str, workflow.configfiles))}): "
        + str(error).removeprefix("config: ")
    ) from None

# the physics code's version: a change to the engine reruns every simulation, visibly
ENGINE_VERSION = engine_version()
# the analysis and figure code's version: a change reruns the analysis, figures and VTK
ANALYSIS_VERSION = analysis_version()

# the report shows the results on disk with this config: warn when they came from another
# (the warning also heads the report: workflow/report/workflow.rst reads this key)
if any(arg.startswith("--report") for arg in sys.argv):
    config["report_warning"] = report_check.report_warning(config)
    if config["report_warning"]:
        logger.warning(config["report_warning"])

# paths, labels and config slices: src/rockshear/pipeline/stages.py (also used by the scripts)
CAMPAIGN_DATASET = stages.CAMPAIGN_DATASET
CALIBRATION_DATASET = stages.CALIBRATION_DATASET
SELECTED_STIFFNESS = stages.SELECTED_STIFFNESS


wildcard_constraints:
    gradation="[A-Za-z0-9_]+",
    sigma="[0-9.]+",
    seed="[0-9]+",
    stiffness="[0-9.e+-]+",
    method="[a-z_]+",
    limit="loosest|densest",
    density="[0-9.]+",


def specimen_file(gradation, seed):
    return stages.specimen_path(gradation, seed)


def campaign_runs():
    return [path for _, path in stages.campaign_runs(config)]


def calibration_runs():
    return [path for _, path in stages.calibration_runs(config)]


def all_specimens():
    return stages.all_specimens(config)


def campaign_stiffness_input(wildcards):
    """With stiffness 'calibrated' the campaign waits for the calibration's choice."""
    if config["campaign"]["stiffness"] == "calibrated":
        return SELECTED_STIFFNESS
    return []


def campaign_stiffness():
    value = config["campaign"]["stiffness"]
    return "calibrated" if value == "calibrated" else float(value)


def calibrated_density_input(wildcards):
    """With specimen.dry_density 'calibrated' the specimens wait for the preparation
    calibration's choice."""
    if config["specimen"]["dry_density"] == "calibrated":
        return stages.CALIBRATED_DENSITY
    return []


def specimen_slice(wildcards):
    return stages.specimen_slice(config, wildcards.gradation)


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
    """A path from the config: in the working directory, else shipped with the workflow,
    else (the study's laboratory file) shipped with the installed package."""
    if os.path.isabs(path) or os.path.exists(path):
        return path
    beside = os.path.join(workflow.basedir, path)
    packaged = (
        importlib.resources.files("rockshear.analysis")
        / "data"
        / os.path.basename(path)
    )
    return beside if os.path.exists(beside) or not packaged.is_file() else str(packaged)


def lab_inputs(wildcards=None):
    """The laboratory reference files: the study's values, and the user's curves if set."""
    files = {"study": shipped_file(config["analysis"]["lab_reference"])}
    if config["analysis"]["lab_curves"]:
        files["curves"] = config["analysis"]["lab_curves"]
    return files


def analysis_params():
    return {**stages.analysis_slice(config), "code_version": ANALYSIS_VERSION}


ANALYSIS_OUTPUTS = [
    f"{TABLES}/{name}.csv"
    for name in (
        "strength",
        "replicate_scatter",
        "envelope_fits",
        "envelope_bands",
        "friction_angle_trend",
        "dilation",
        "calibration_error",
        "findings",
        "table1_gradations",
        "table2_micro_parameters",
    )
] + [SELECTED_STIFFNESS]

FIGURE_NAMES = [
    "fig03_stress_strain",
    "fig04_envelopes",
    "fig05_friction_angles",
    "fig06_vertical_displacement",
    "fig07_clump_templates",
    "fig08_specimen_in_box",
    "fig10_normal_stress",
    "fig11_stiffness_sweep",
    "fig12_dem_vs_lab",
    "fig13_post_shear_layers",
    "fig14_displacement_vectors",
    "fig15_force_chains",
]


# figs 8, 13-15 show one run (figures.snapshot_* in the config)
FIGURES = "results/figures"


def snapshot_run():
    figures = config["figures"]
    gradation = figures["snapshot_gradation"] or config["campaign"]["gradations"][0]
    stress = figures["snapshot_normal_stress_kpa"] or min(
        config["test"]["normal_stresses_kpa"]
    )
    return stages.campaign_run_path(gradation, stress, 1)


SNAPSHOT_RUN = snapshot_run()


# what each figure reads from the config besides its inputs: the laboratory comparison (the
# analysis slice: lab curves are smoothed), the calibration gradation, the snapshot strains
LAB_FIGURES = ("fig04", "fig05", "fig06", "fig11", "fig12")
SNAPSHOT_STRAINS = {"fig14": "displacement_strains", "fig15": "force_chain_strains"}
# the figures of mean curves over replicates: they honour analysis.exclude_failed
MEAN_CURVE_FIGURES = ("fig03", "fig06", "fig10", "fig11", "fig12")


def figure_params(name):
    """Only the config a figure uses, so that another option redraws no other figure."""
    params = {
        "figure": name,
        "dpi": config["figures"]["dpi"],
        "code_version": ANALYSIS_VERSION,
    }
    if name in LAB_FIGURES:
        params["lab"] = stages.analysis_slice(config)
    if name == "fig11":
        params["calibration_gradation"] = config["calibration"]["gradation"]
    if name in SNAPSHOT_STRAINS:
        params["strains"] = config["figures"][SNAPSHOT_STRAINS[name]]
    if name in MEAN_CURVE_FIGURES:
        params["exclude_failed"] = config["analysis"]["exclude_failed"]
    return params


def figure_files(name, stem, category):
    return {
        "png": report(
            f"{FIGURES}/{name}_{stem}.png",
            category=category,
            subcategory=f"Fig. {int(name[3:])}: {stem.replace('_', ' ')}",
            caption=f"../report/{name}.rst",
        ),
        "pdf": f"{FIGURES}/{name}_{stem}.pdf",
    }


def vtk_folders():
    return stages.campaign_vtk_folders(config)
