# Figures: one rule each, PNG and PDF in results/figures/, captioned in the report.
# Partial target: figures. Helpers in common.smk.


rule fig03_stress_strain:
    input:
        campaign=CAMPAIGN_DATASET,
    output:
        **figure_files("fig03", "stress_strain", "Curves"),
    log:
        "logs/figures/fig03.log",
    benchmark:
        "benchmarks/figures/fig03.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        **figure_params("fig03"),
    script:
        "../scripts/figure.py"


rule fig04_envelopes:
    input:
        unpack(lab_inputs),
        strength=f"{TABLES}/strength.csv",
        fits=f"{TABLES}/envelope_fits.csv",
        bands=f"{TABLES}/envelope_bands.csv",
        campaign=CAMPAIGN_DATASET,  # its inertial numbers: a smoke test says so
    output:
        **figure_files("fig04", "envelopes", "Envelopes"),
    log:
        "logs/figures/fig04.log",
    benchmark:
        "benchmarks/figures/fig04.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        **figure_params("fig04"),
    script:
        "../scripts/figure.py"


rule fig05_friction_angles:
    input:
        unpack(lab_inputs),
        strength=f"{TABLES}/strength.csv",
        fits=f"{TABLES}/envelope_fits.csv",
        campaign=CAMPAIGN_DATASET,  # its inertial numbers: a smoke test says so
    output:
        **figure_files("fig05", "friction_angles", "Envelopes"),
    log:
        "logs/figures/fig05.log",
    benchmark:
        "benchmarks/figures/fig05.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        **figure_params("fig05"),
    script:
        "../scripts/figure.py"


rule fig06_vertical_displacement:
    input:
        unpack(lab_inputs),
        campaign=CAMPAIGN_DATASET,
    output:
        **figure_files("fig06", "vertical_displacement", "Curves"),
    log:
        "logs/figures/fig06.log",
    benchmark:
        "benchmarks/figures/fig06.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        **figure_params("fig06"),
    script:
        "../scripts/figure.py"


rule fig07_clump_templates:
    input:
        specimen=specimen_file(config["campaign"]["gradations"][0], 1),
    output:
        **figure_files("fig07", "clump_templates", "Particles"),
    log:
        "logs/figures/fig07.log",
    benchmark:
        "benchmarks/figures/fig07.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        **figure_params("fig07"),
    script:
        "../scripts/figure.py"


rule fig08_specimen_in_box:
    input:
        run=SNAPSHOT_RUN,
    output:
        **figure_files("fig08", "specimen_in_box", "Particles"),
    log:
        "logs/figures/fig08.log",
    benchmark:
        "benchmarks/figures/fig08.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        **figure_params("fig08"),
    script:
        "../scripts/figure.py"


rule fig10_normal_stress:
    input:
        campaign=CAMPAIGN_DATASET,
    output:
        **figure_files("fig10", "normal_stress", "Curves"),
    log:
        "logs/figures/fig10.log",
    benchmark:
        "benchmarks/figures/fig10.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        **figure_params("fig10"),
    script:
        "../scripts/figure.py"


rule fig11_stiffness_sweep:
    input:
        unpack(lab_inputs),
        calibration=CALIBRATION_DATASET,
    output:
        **figure_files("fig11", "stiffness_sweep", "Calibration"),
    log:
        "logs/figures/fig11.log",
    benchmark:
        "benchmarks/figures/fig11.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        **figure_params("fig11"),
    script:
        "../scripts/figure.py"


rule fig12_dem_vs_lab:
    input:
        unpack(lab_inputs),
        campaign=CAMPAIGN_DATASET,
    output:
        **figure_files("fig12", "dem_vs_lab", "Calibration"),
    log:
        "logs/figures/fig12.log",
    benchmark:
        "benchmarks/figures/fig12.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        **figure_params("fig12"),
    script:
        "../scripts/figure.py"


rule fig13_post_shear_layers:
    input:
        run=SNAPSHOT_RUN,
    output:
        **figure_files("fig13", "post_shear_layers", "Particles"),
    log:
        "logs/figures/fig13.log",
    benchmark:
        "benchmarks/figures/fig13.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        **figure_params("fig13"),
    script:
        "../scripts/figure.py"


rule fig14_displacement_vectors:
    input:
        run=SNAPSHOT_RUN,
    output:
        **figure_files("fig14", "displacement_vectors", "Particles"),
    log:
        "logs/figures/fig14.log",
    benchmark:
        "benchmarks/figures/fig14.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        **figure_params("fig14"),
    script:
        "../scripts/figure.py"


rule fig15_force_chains:
    input:
        run=SNAPSHOT_RUN,
    output:
        **figure_files("fig15", "force_chains", "Particles"),
    log:
        "logs/figures/fig15.log",
    benchmark:
        "benchmarks/figures/fig15.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        **figure_params("fig15"),
    script:
        "../scripts/figure.py"


rule figures:
    input:
        expand(f"{FIGURES}/{{name}}.{{ext}}", name=FIGURE_NAMES, ext=["png", "pdf"]),
