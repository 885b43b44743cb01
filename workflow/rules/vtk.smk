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
    script:
        "../scripts/export_vtk.py"


def vtk_folders():
    return [
        run.replace("results/runs/", "results/vtk/").removesuffix(".nc")
        for run in campaign_runs()
    ]


rule vtk:
    input:
        vtk_folders(),
