# ParaView output: every snapshot of a run as VTK PolyData series (.pvd + .vtp).
# Partial target: vtk. The same as `rockshear export-vtk RUN.nc -o DIR`.


rule export_vtk:
    input:
        stages.CAMPAIGN_RUN,
    output:
        directory(stages.CAMPAIGN_VTK),
    log:
        "logs/vtk/campaign/{gradation}/{sigma}kPa/seed{seed}.log",
    benchmark:
        "benchmarks/vtk/campaign/{gradation}/{sigma}kPa/seed{seed}.tsv"
    conda:
        "../envs/rockshear.yaml"
    params:
        code_version=ANALYSIS_VERSION,
    script:
        "../scripts/export_vtk.py"


rule vtk:
    input:
        vtk_folders(),
