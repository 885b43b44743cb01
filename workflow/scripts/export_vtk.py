"""A run's snapshots as VTK files for ParaView (see rules/vtk.smk).

Outside Snakemake: ``main(run, folder)``, or ``rockshear export-vtk RUN.nc -o DIR``.
"""

import sys

from rockshear.export.vtk import export_vtk


def main(run, folder, stream=sys.stderr):
    written = export_vtk(run, folder)
    print(f"{len(written)} files in {folder}", file=stream)
    return written


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(sm.input[0], sm.output[0])
