# Studies that choose a setting of the campaign (not part of `all`): the shearing rate at
# which halving it changes the peak by less than 5 % (the study's default config, gradation
# A), and the preparation method (`snakemake --cores 2 preparation_study`).


rule rate_study:
    output:
        runs="results/studies/rate_study_runs.csv",
        summary="results/studies/rate_study.csv",
    log:
        "logs/studies/rate_study.log",
    benchmark:
        "benchmarks/studies/rate_study.tsv"
    conda:
        "../envs/rockshear.yaml"
    threads: 1
    params:
        seeds=[1, 2],
        velocities=[0.1, 0.05, 0.025],
        normal_stress_kpa=50.0,
    script:
        "../scripts/rate_study.py"


use rule specimen as preparation_specimen with:
    output:
        stages.PREPARATION_SPECIMEN,
    log:
        stages.job_log("preparation_specimen"),
    benchmark:
        stages.job_benchmark("preparation_specimen")
    resources:
        mem_mb=job_mem_mb("preparation_specimen"),
        runtime=job_runtime("preparation_specimen"),
    params:
        config=lambda w: stages.preparation_specimen_slice(
            config, w.method, w.gradation
        ),
        engine_version=ENGINE_VERSION,


use rule campaign_run as preparation_run with:
    input:
        specimen=stages.PREPARATION_SPECIMEN,
    output:
        stages.PREPARATION_RUN,
    log:
        stages.job_log("preparation_run"),
    benchmark:
        stages.job_benchmark("preparation_run")
    resources:
        mem_mb=job_mem_mb("preparation_run"),
        runtime=job_runtime("preparation_run"),
    params:
        config=stages.shear_slice(config),
        stiffness=config["contact"]["stiffness"],
        normal_stress_kpa=lambda w: float(w.sigma),
        engine_version=ENGINE_VERSION,


rule preparation_study:
    input:
        runs=[path for _, path in stages.preparation_runs(config)],
        study=lab_inputs()["study"],
    output:
        table=stages.PREPARATION_TABLE,
        rows=stages.PREPARATION_TABLE.replace(".csv", "_runs.csv"),
        png=stages.PREPARATION_FIGURE,
        pdf=stages.PREPARATION_FIGURE.replace(".png", ".pdf"),
    log:
        "logs/studies/preparation_study.log",
    benchmark:
        "benchmarks/studies/preparation_study.tsv"
    conda:
        "../envs/rockshear.yaml"
    threads: 1
    params:
        labels=[labels for labels, _ in stages.preparation_runs(config)],
        options=stages.analysis_slice(config),
        code_version=ANALYSIS_VERSION,
    script:
        "../scripts/preparation_study.py"


use rule specimen as limit_specimen with:
    output:
        stages.LIMIT_SPECIMEN,
    log:
        stages.job_log("limit_specimen"),
    benchmark:
        stages.job_benchmark("limit_specimen")
    resources:
        mem_mb=job_mem_mb("limit_specimen"),
        runtime=job_runtime("limit_specimen"),
    params:
        config=lambda w: stages.limit_specimen_slice(config, w.limit, w.gradation),
        engine_version=ENGINE_VERSION,


rule material_limits:
    input:
        specimens=[path for _, path in stages.limit_specimens(config)],
        runs=[path for _, path in stages.critical_state_runs(config)],
    output:
        stages.LIMITS_TABLE,
    log:
        "logs/studies/material_limits.log",
    benchmark:
        "benchmarks/studies/material_limits.tsv"
    conda:
        "../envs/rockshear.yaml"
    threads: 1
    params:
        specimen_labels=[labels for labels, _ in stages.limit_specimens(config)],
        run_labels=[labels for labels, _ in stages.critical_state_runs(config)],
        target_porosity=1.0
        - stages.nominal_dry_density(config) / config["specimen"]["solid_density"],
        band_diameters=config["material_limits"]["shear_zone_diameters"],
        code_version=ANALYSIS_VERSION,
    script:
        "../scripts/material_limits.py"


# the calibrated preparation: a labelled departure from the study's density
use rule specimen as density_specimen with:
    input:
        calibrated_density=[],
    output:
        stages.DENSITY_SPECIMEN,
    log:
        stages.job_log("density_specimen"),
    benchmark:
        stages.job_benchmark("density_specimen")
    resources:
        mem_mb=job_mem_mb("density_specimen"),
        runtime=job_runtime("density_specimen"),
    params:
        config=lambda w: stages.density_specimen_slice(config, float(w.density)),
        engine_version=ENGINE_VERSION,


use rule campaign_run as density_run with:
    input:
        specimen=stages.DENSITY_SPECIMEN,
    output:
        stages.DENSITY_RUN,
    log:
        stages.job_log("density_run"),
    benchmark:
        stages.job_benchmark("density_run")
    resources:
        mem_mb=job_mem_mb("density_run"),
        runtime=job_runtime("density_run"),
    params:
        config=stages.shear_slice(config),
        stiffness=config["contact"]["stiffness"],
        normal_stress_kpa=config["preparation_calibration"]["normal_stress_kpa"],
        engine_version=ENGINE_VERSION,


rule calibrate_preparation:
    input:
        runs=[path for _, path in stages.density_runs(config)],
        study=lab_inputs()["study"],
    output:
        table=stages.DENSITY_TABLE,
        selected=stages.CALIBRATED_DENSITY,
    log:
        "logs/studies/calibrate_preparation.log",
    benchmark:
        "benchmarks/studies/calibrate_preparation.tsv"
    conda:
        "../envs/rockshear.yaml"
    threads: 1
    params:
        labels=[labels for labels, _ in stages.density_runs(config)],
        sweep=config["preparation_calibration"],
        options=stages.analysis_slice(config),
        code_version=ANALYSIS_VERSION,
    script:
        "../scripts/preparation_choice.py"
