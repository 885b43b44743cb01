rule aggregate_campaign:
    input:
        runs=campaign_runs(),
    output:
        CAMPAIGN_DATASET,
    log:
        "logs/aggregate/campaign.log",
    benchmark:
        "benchmarks/aggregate/campaign.tsv"
    conda:
        "../envs/rockshear.yaml"
    threads: 1
    params:
        dims=["gradation", "normal_stress", "replicate"],
        code_version=ANALYSIS_VERSION,
        grid={
            "max_shear_strain": config["test"]["max_shear_strain"],
            "interval": config["test"]["output_interval_strain"],
        },
    script:
        "../scripts/aggregate.py"


rule aggregate_calibration:
    input:
        runs=calibration_runs(),
    output:
        CALIBRATION_DATASET,
    log:
        "logs/aggregate/calibration.log",
    benchmark:
        "benchmarks/aggregate/calibration.tsv"
    conda:
        "../envs/rockshear.yaml"
    threads: 1
    params:
        dims=["stiffness", "normal_stress", "replicate"],
        code_version=ANALYSIS_VERSION,
        grid={
            "max_shear_strain": config["test"]["max_shear_strain"],
            "interval": config["test"]["output_interval_strain"],
        },
    script:
        "../scripts/aggregate.py"
