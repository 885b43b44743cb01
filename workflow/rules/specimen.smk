rule specimen:
    output:
        "results/specimens/{gradation}/seed{seed}.nc",
    log:
        "logs/specimen/{gradation}/seed{seed}.log",
    benchmark:
        "benchmarks/specimen/{gradation}/seed{seed}.tsv"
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
