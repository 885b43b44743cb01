rule campaign_run:
    input:
        specimen=stages.SPECIMEN,
        selected_stiffness=campaign_stiffness_input,
    output:
        stages.CAMPAIGN_RUN,
    log:
        stages.job_log("campaign"),
    benchmark:
        stages.job_benchmark("campaign")
    conda:
        "../envs/rockshear.yaml"
    threads: config["engine"]["threads"]
    resources:
        mem_mb=job_mem_mb("campaign"),
        runtime=job_runtime("campaign"),
    params:
        config=stages.shear_slice(config),
        stiffness=campaign_stiffness(),
        normal_stress_kpa=lambda w: float(w.sigma),
        engine_version=ENGINE_VERSION,
    script:
        "../scripts/shear.py"


rule campaign:
    input:
        CAMPAIGN_DATASET,
        campaign_runs(),
