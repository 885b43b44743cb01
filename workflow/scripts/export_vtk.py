"""Snakemake wrapper: a run's snapshots as VTK files for ParaView (see rules/vtk.smk)."""

import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake global)

from rockshear.export.vtk import export_vtk  # noqa: E402

sm = snakemake  # noqa: F821
written = export_vtk(sm.input[0], sm.output[0])
print(f"{len(written)} files in {sm.output[0]}", file=sys.stderr)
