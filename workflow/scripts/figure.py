"""Snakemake wrapper: one figure, as PNG and PDF (see rules/figures.smk).

Each figure function takes datasets or tables and returns a matplotlib Figure; this edge
only opens the inputs, calls it and writes both files atomically.
"""

import sys

sys.stderr = open(snakemake.log[0], "w", buffering=1)  # noqa: F821 (snakemake global)

import matplotlib  # noqa: E402

matplotlib.use("Agg")

import pandas as pd  # noqa: E402
import xarray as xr  # noqa: E402

from rockshear.analysis.lab import reference_for  # noqa: E402
from rockshear.figures import curves, notes, particles  # noqa: E402
from rockshear.store.io import save_figure  # noqa: E402

sm = snakemake  # noqa: F821
inputs, name = sm.input, sm.params.figure


def dataset(key):
    return xr.load_dataset(getattr(inputs, key))


def results_inertial_number():
    """The largest inertial number of the results this figure shows (NaN for none)."""
    keys = [k for k in ("campaign", "calibration", "run") if hasattr(inputs, k)]
    return notes.largest_inertial_number(*(dataset(k) for k in keys))


strains = sm.params.strains


def table(key):
    return pd.read_csv(getattr(inputs, key))


def reference():
    lab = sm.params.lab
    return reference_for(
        inputs.study, getattr(inputs, "curves", None), lab["analysis"], lab["box_width"]
    )


DRAW = {
    "fig03": lambda: curves.fig03_stress_strain(dataset("campaign")),
    "fig04": lambda: curves.fig04_envelopes(
        table("strength"), table("fits"), table("bands"), reference()
    ),
    "fig05": lambda: curves.fig05_friction_angles(table("strength"), table("fits"), reference()),
    "fig06": lambda: curves.fig06_vertical_displacement(dataset("campaign"), reference()),
    "fig07": lambda: particles.fig07_clump_templates(dataset("specimen")),
    "fig08": lambda: particles.fig08_specimen_in_box(dataset("run")),
    "fig10": lambda: curves.fig10_normal_stress(dataset("campaign")),
    "fig11": lambda: curves.fig11_stiffness_sweep(
        dataset("calibration"), reference(), sm.params.calibration_gradation
    ),
    "fig12": lambda: curves.fig12_dem_vs_lab(dataset("campaign"), reference()),
    "fig13": lambda: particles.fig13_post_shear_layers(dataset("run")),
    "fig14": lambda: particles.fig14_displacement_vectors(dataset("run"), strains["fig14"]),
    "fig15": lambda: particles.fig15_force_chains(dataset("run"), strains["fig15"]),
}
figure = DRAW[name]()
if notes.mark_smoke_test(figure, results_inertial_number()):
    print(f"{name}: marked as a smoke test (inertial number above the limit)", file=sys.stderr)
save_figure(figure, sm.output.png, dpi=sm.params.dpi)
save_figure(figure, sm.output.pdf)
print(f"{name}: {sm.output.png}, {sm.output.pdf}", file=sys.stderr)
