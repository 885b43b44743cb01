# ParaView output: every snapshot of a run as VTK PolyData series (.pvd + .vtp).
# Partial target: vtk. The same as `rockshear export-vtk RUN.nc -o DIR`.


rule export_vtk:
    input:
        "results/runs/campaign/{gradation}/{sigma}kPa/seed{seed}.nc",
    output:
        directory("results/vtk/campaign/{gradation}/{sigma}kPa/seed{seed}"),
    log:
        "logs/vtk/campaign/{gradation}/{sigma}kPa/seed{seed}.log",
    conda:
        "../envs/rockshear.yaml"
    params:
        code_version=ANALYSIS_VERSION,
    script:
        "../scripts/export_vtk.py"


rule vtk:
    input:
        vtk_folders(),
