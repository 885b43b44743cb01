# Analysis: what the engineer reads, from the aggregated datasets (no simulation here).
# Partial target: analysis. Helpers in common.smk.


rule strength:
    input:
        CAMPAIGN_DATASET,
    output:
        report(
            f"{TABLES}/strength.csv",
            category="Tables",
            caption="../report/strength.rst",
            subcategory="Peak strength",
        ),
    log:
        "logs/analysis/strength.log",
    benchmark:
        "benchmarks/analysis/strength.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        options=analysis_params(),
    script:
        "../scripts/strength.py"


rule replicate_scatter:
    input:
        CAMPAIGN_DATASET,
    output:
        report(
            f"{TABLES}/replicate_scatter.csv",
            category="Tables",
            caption="../report/replicate_scatter.rst",
            subcategory="Peak strength",
        ),
    log:
        "logs/analysis/replicate_scatter.log",
    benchmark:
        "benchmarks/analysis/replicate_scatter.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        options=analysis_params(),
    script:
        "../scripts/replicate_scatter.py"


rule envelopes:
    input:
        unpack(lab_inputs),
        strength=f"{TABLES}/strength.csv",
    output:
        fits=report(
            f"{TABLES}/envelope_fits.csv",
            category="Tables",
            caption="../report/envelope_fits.rst",
            subcategory="Strength envelopes",
        ),
        bands=f"{TABLES}/envelope_bands.csv",
    log:
        "logs/analysis/envelopes.log",
    benchmark:
        "benchmarks/analysis/envelopes.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        options=analysis_params(),
    script:
        "../scripts/envelopes.py"


rule friction_angles:
    input:
        strength=f"{TABLES}/strength.csv",
        fits=f"{TABLES}/envelope_fits.csv",
    output:
        report(
            f"{TABLES}/friction_angle_trend.csv",
            category="Tables",
            caption="../report/friction_angle_trend.rst",
            subcategory="Friction angles",
        ),
    log:
        "logs/analysis/friction_angles.log",
    benchmark:
        "benchmarks/analysis/friction_angles.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        code_version=ANALYSIS_VERSION,
    script:
        "../scripts/friction_angles.py"


rule dilation:
    input:
        CAMPAIGN_DATASET,
    output:
        report(
            f"{TABLES}/dilation.csv",
            category="Tables",
            caption="../report/dilation.rst",
            subcategory="Dilation",
        ),
    log:
        "logs/analysis/dilation.log",
    benchmark:
        "benchmarks/analysis/dilation.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        options=analysis_params(),
    script:
        "../scripts/dilation.py"


rule calibration_choice:
    input:
        unpack(lab_inputs),
        dataset=CALIBRATION_DATASET,
    output:
        runs=f"{TABLES}/calibration_runs.csv",
        errors=report(
            f"{TABLES}/calibration_error.csv",
            category="Calibration",
            caption="../report/calibration_error.rst",
            subcategory="Error per stiffness",
        ),
        selected=report(
            SELECTED_STIFFNESS,
            category="Calibration",
            subcategory="Chosen stiffness",
            caption="../report/selected.rst",
        ),
    log:
        "logs/analysis/calibration_choice.log",
    benchmark:
        "benchmarks/analysis/calibration_choice.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        options=analysis_params(),
        gradation=config["calibration"]["gradation"],
        refine=config["calibration"]["refine"],
    script:
        "../scripts/calibration_choice.py"


rule findings:
    input:
        unpack(lab_inputs),
        strength=f"{TABLES}/strength.csv",
        fits=f"{TABLES}/envelope_fits.csv",
        dilation=f"{TABLES}/dilation.csv",
        calibration=f"{TABLES}/calibration_runs.csv",
    output:
        report(
            f"{TABLES}/findings.csv",
            category="Findings",
            caption="../report/findings.rst",
            subcategory="The study's conclusions",
        ),
    log:
        "logs/analysis/findings.log",
    benchmark:
        "benchmarks/analysis/findings.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        options=analysis_params(),
        gradation_order=sorted(
            config["campaign"]["gradations"],
            key=lambda g: config["gradations"][g]["d_min"],
        ),
    script:
        "../scripts/findings.py"


rule study_tables:
    input:
        specimens=[specimen_file(g, 1) for g in config["campaign"]["gradations"]],
    output:
        table1=report(
            f"{TABLES}/table1_gradations.csv",
            category="Tables",
            caption="../report/table1.rst",
            subcategory="Study tables",
        ),
        table2=report(
            f"{TABLES}/table2_micro_parameters.csv",
            category="Tables",
            caption="../report/table2.rst",
            subcategory="Study tables",
        ),
    log:
        "logs/analysis/study_tables.log",
    benchmark:
        "benchmarks/analysis/study_tables.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        gradations={
            g: config["gradations"][g] for g in config["campaign"]["gradations"]
        },
        specimen=config["specimen"],
        contact=config["contact"],
        stiffness=config["campaign"]["stiffness"],
        code_version=ANALYSIS_VERSION,
    script:
        "../scripts/study_tables.py"


rule analysis:
    input:
        ANALYSIS_OUTPUTS,
