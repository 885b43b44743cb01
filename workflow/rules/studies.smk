# Studies that choose a setting of the campaign (not part of `all`): the shearing rate at
# which halving it changes the peak by less than 5 % (the study's default config, gradation A).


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
