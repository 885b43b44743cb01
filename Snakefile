# rockshear: the numerical direct-shear campaign of the study as one DAG.
# `snakemake --cores 2` runs it all; partial targets: specimens, calibrate, campaign,
# analysis, figures, vtk. `snakemake --report results/report.html` collects the results.
from snakemake.utils import min_version

min_version("9.0")  # the extras ask for snakemake>=9


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/specimen.smk"
include: "workflow/rules/shear.smk"
include: "workflow/rules/calibration.smk"
include: "workflow/rules/aggregate.smk"
include: "workflow/rules/analysis.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/vtk.smk"
include: "workflow/rules/studies.smk"


# the run files are listed too, so that a deleted run is made again (Snakemake would
# otherwise leave a missing intermediate file alone while the dataset is up to date)
rule all:
    default_target: True
    input:
        CAMPAIGN_DATASET,
        CALIBRATION_DATASET,
        campaign_runs(),
        calibration_runs(),
        ANALYSIS_OUTPUTS,
        rules.figures.input,
        vtk_folders(),
