rule aggregate_campaign:
    input:
        runs=campaign_runs(),
    output:
        report(
            CAMPAIGN_DATASET,
            category="Datasets",
            subcategory="Campaign",
            caption="../report/campaign_dataset.rst",
        ),
    log:
        "logs/aggregate/campaign.log",
    benchmark:
        "benchmarks/aggregate/campaign.tsv"
    conda:
        "../envs/rockshear.yaml"
    threads: 1
    params:
        dims=["gradation", "normal_stress", "replicate"],
        labels=[labels for labels, _ in stages.campaign_runs(config)],
        code_version=ANALYSIS_VERSION,
        grid=stages.grid_slice(config),
    script:
        "../scripts/aggregate.py"


use rule aggregate_campaign as aggregate_calibration with:
    input:
        runs=calibration_runs(),
    output:
        report(
            CALIBRATION_DATASET,
            category="Datasets",
            subcategory="Calibration",
            caption="../report/calibration_dataset.rst",
        ),
    log:
        "logs/aggregate/calibration.log",
    benchmark:
        "benchmarks/aggregate/calibration.tsv"
    params:
        dims=["stiffness", "normal_stress", "replicate"],
        labels=[labels for labels, _ in stages.calibration_runs(config)],
        code_version=ANALYSIS_VERSION,
        grid=stages.grid_slice(config),
