# Studies that choose a setting of the campaign (not part of `all`): the shearing rate and
# the time-step safety (docs/numerics.md; 4 seeds of every gradation at 50 and 200 kPa, the
# default specimens reused), and the preparation method (`snakemake --cores 2
# preparation_study`).


NUMERICS_SEEDS = [1, 2, 3, 4]


rule rate_study:
    input:
        specimens=[
            stages.specimen_path(g, s)
            for g in config["campaign"]["gradations"]
            for s in NUMERICS_SEEDS
        ],
    output:
        summary="results/studies/rate_study/numerics_study.csv",
        runs="results/studies/rate_study/numerics_study_runs.csv",
    log:
        "logs/studies/rate_study.log",
    benchmark:
        "benchmarks/studies/rate_study.tsv"
    conda:
        "../envs/rockshear.yaml"
    threads: 1
    params:
        safety=[1.0],
        velocities=[0.05, 0.025, 0.0125],
        stresses=[50.0, 200.0],
        seeds=NUMERICS_SEEDS,
        gradations=config["campaign"]["gradations"],
    script:
        "../scripts/numerics_study.py"


use rule rate_study as time_step_study with:
    output:
        summary="results/studies/time_step_study/numerics_study.csv",
        runs="results/studies/time_step_study/numerics_study_runs.csv",
    log:
        "logs/studies/time_step_study.log",
    benchmark:
        "benchmarks/studies/time_step_study.tsv"
    params:
        safety=[0.5, 0.75, 1.0, 1.25, 1.5],
        velocities=[0.025],
        stresses=[50.0, 200.0],
        seeds=NUMERICS_SEEDS,
        gradations=config["campaign"]["gradations"],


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
