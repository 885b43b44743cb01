rule specimen:
    input:
        calibrated_density=calibrated_density_input,
    output:
        stages.SPECIMEN,
    log:
        stages.job_log("specimen"),
    benchmark:
        stages.job_benchmark("specimen")
    conda:
        "../envs/rockshear.yaml"
    threads: config["engine"]["threads"]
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
