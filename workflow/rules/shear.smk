rule campaign_run:
    input:
        specimen="results/specimens/{gradation}/seed{seed}.nc",
        selected_stiffness=campaign_stiffness_input,
    output:
        "results/runs/campaign/{gradation}/{sigma}kPa/seed{seed}.nc",
    log:
        "logs/campaign/{gradation}/{sigma}kPa/seed{seed}.log",
    benchmark:
        "benchmarks/campaign/{gradation}/{sigma}kPa/seed{seed}.tsv"
    conda:
        "../envs/rockshear.yaml"
    threads: 1
    resources:
        mem_mb=job_mem_mb("campaign"),
        runtime=job_runtime("campaign"),
    params:
        config=shear_test_slice(),
        stiffness=campaign_stiffness(),
        normal_stress_kpa=lambda w: float(w.sigma),
        engine_version=ENGINE_VERSION,
    script:
        "../scripts/shear.py"


rule campaign:
    input:
        CAMPAIGN_DATASET,
        campaign_runs(),
