rule specimen:
    input:
        calibrated_density=calibrated_density_input,
    output:
        stages.SPECIMEN,
    log:
        stages.log_path(stages.SPECIMEN, "specimen"),
    benchmark:
        stages.benchmark_path(stages.SPECIMEN, "specimen")
    conda:
        "../envs/rockshear.yaml"
    threads: 1
    resources:
        mem_mb=job_mem_mb("specimen"),
        runtime=job_runtime("specimen"),
    params:
        config=specimen_slice,
        engine_version=ENGINE_VERSION,
    script:
        "../scripts/specimen.py"


rule specimens:
    input:
        all_specimens(),
