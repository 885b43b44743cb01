rule calibration_run:
    input:
        specimen=lambda w: specimen_file(config["calibration"]["gradation"], w.seed),
    output:
        "results/runs/calibration/k{stiffness}/{sigma}kPa/seed{seed}.nc",
    log:
        "logs/calibration/k{stiffness}/{sigma}kPa/seed{seed}.log",
    benchmark:
        "benchmarks/calibration/k{stiffness}/{sigma}kPa/seed{seed}.tsv"
    conda:
        "../envs/rockshear.yaml"
    threads: 1
    resources:
        mem_mb=job_mem_mb("calibration"),
        runtime=job_runtime("calibration"),
    params:
        config=shear_test_slice(),
        stiffness=lambda w: float(w.stiffness),
        normal_stress_kpa=lambda w: float(w.sigma),
        engine_version=ENGINE_VERSION,
    script:
        "../scripts/shear.py"


rule calibrate:
    input:
        CALIBRATION_DATASET,
        calibration_runs(),
