"""One figure, as PNG and PDF (see rules/figures.smk).

Each figure function takes datasets or tables and returns a matplotlib Figure; this edge
only opens the inputs, calls it and writes both files atomically.

Outside Snakemake: ``main(name, inputs, png, pdf, dpi, lab, calibration_gradation,
strains, exclude_failed)``, with ``inputs`` {key: file} under the keys of the figure's rule.
"""

import sys

import matplotlib

matplotlib.use("Agg")

import pandas as pd  # noqa: E402
import xarray as xr  # noqa: E402

from rockshear.analysis.aggregate import passed_runs  # noqa: E402
from rockshear.analysis.lab import reference_for  # noqa: E402
from rockshear.figures import curves, notes, particles  # noqa: E402
from rockshear.store.io import save_figure  # noqa: E402


def draw(name, inputs, lab=None, calibration_gradation=None, strains=None, exclude_failed=False):
    """The Figure ``name`` (fig03 ... fig15) from ``inputs`` {key: file}; ``lab``: the
    analysis slice (figures compared with the laboratory), ``calibration_gradation`` (fig11),
    ``strains``: the snapshot strains (fig14, fig15); ``exclude_failed``: the curves are means
    of the runs that passed every quality gate (config ``analysis.exclude_failed``)."""

    def dataset(key):
        ds = xr.load_dataset(inputs[key])
        return passed_runs(ds) if exclude_failed and key in ("campaign", "calibration") else ds

    def table(key):
        return pd.read_csv(inputs[key])

    def reference():
        return reference_for(
            inputs["study"], inputs.get("curves"), lab["analysis"], lab["box_width"]
        )

    figures = {
        "fig03": lambda: curves.fig03_stress_strain(dataset("campaign")),
        "fig04": lambda: curves.fig04_envelopes(
            table("strength"), table("fits"), table("bands"), reference()
        ),
        "fig05": lambda: curves.fig05_friction_angles(
            table("strength"), table("fits"), reference()
        ),
        "fig06": lambda: curves.fig06_vertical_displacement(dataset("campaign"), reference()),
        "fig07": lambda: particles.fig07_clump_templates(dataset("specimen")),
        "fig08": lambda: particles.fig08_specimen_in_box(dataset("run")),
        "fig10": lambda: curves.fig10_normal_stress(dataset("campaign")),
        "fig11": lambda: curves.fig11_stiffness_sweep(
            dataset("calibration"), reference(), calibration_gradation
        ),
        "fig12": lambda: curves.fig12_dem_vs_lab(dataset("campaign"), reference()),
        "fig13": lambda: particles.fig13_post_shear_layers(dataset("run")),
        "fig14": lambda: particles.fig14_displacement_vectors(dataset("run"), strains),
        "fig15": lambda: particles.fig15_force_chains(dataset("run"), strains),
    }
    figure = figures[name]()
    # the largest inertial number of the results shown (NaN for none) marks a smoke test
    shown = [xr.load_dataset(inputs[k]) for k in ("campaign", "calibration", "run") if k in inputs]
    smoke_test = notes.mark_smoke_test(figure, notes.largest_inertial_number(*shown))
    return figure, smoke_test


def main(
    name,
    inputs,
    png,
    pdf,
    dpi,
    lab=None,
    calibration_gradation=None,
    strains=None,
    exclude_failed=False,
    stream=sys.stderr,
):
    figure, smoke_test = draw(name, inputs, lab, calibration_gradation, strains, exclude_failed)
    if smoke_test:
        print(f"{name}: marked as a smoke test (inertial number above the limit)", file=stream)
    save_figure(figure, png, dpi=dpi)
    save_figure(figure, pdf)
    print(f"{name}: {png}, {pdf}", file=stream)
    return figure


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stderr = open(sm.log[0], "w", buffering=1)
    main(
        sm.params.figure,
        {key: value for key, value in sm.input.items()},
        sm.output.png,
        sm.output.pdf,
        sm.params.dpi,
        sm.params.get("lab"),
        sm.params.get("calibration_gradation"),
        sm.params.get("strains"),
        sm.params.get("exclude_failed", False),
    )
