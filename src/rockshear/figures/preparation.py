"""The preparation study's figure: peak and compression per method, next to the laboratory."""

import numpy as np
from matplotlib.figure import Figure

from .curves import colour


def preparation_figure(table):
    """Two rows (peak shear stress, largest compression) by gradation; one group of bars per
    normal stress, one bar per method (mean, error bar the 95 % interval of the mean); eq. 1's
    peak and the laboratory's compression as black ticks."""
    gradations = sorted(table["gradation"].unique())
    methods = list(dict.fromkeys(table["method"]))
    stresses = sorted(table["normal_stress_kpa"].unique())
    fig = Figure(figsize=(4.2 * len(gradations), 6.4), layout="constrained")
    axes = fig.subplots(2, len(gradations), squeeze=False)
    width = 0.8 / len(methods)
    rows = (
        ("peak_kpa", "eq1_peak_kpa", "peak shear stress (kPa)", "eq. 1"),
        ("max_compression_mm", "lab_max_compression_mm", "largest compression (mm)", "laboratory"),
    )
    for col, g in enumerate(gradations):
        for row, (measure, lab, label, lab_label) in enumerate(rows):
            ax = axes[row, col]
            for k, method in enumerate(methods):
                cells = table[(table.gradation == g) & (table.method == method)]
                cells = cells.set_index("normal_stress_kpa").reindex(stresses)
                x = np.arange(len(stresses)) + (k - (len(methods) - 1) / 2) * width
                ax.bar(
                    x,
                    cells[f"{measure}_mean"],
                    width,
                    yerr=cells[f"{measure}_ci95"],
                    color=colour(k, len(methods)),
                    label=method.replace("_", " "),
                    capsize=3,
                )
            reference = table[table.gradation == g].groupby("normal_stress_kpa")[lab].first()
            reference = reference.reindex(stresses)
            shown = np.isfinite(reference.values)
            ax.scatter(
                np.arange(len(stresses))[shown],
                reference.values[shown],
                marker="_",
                s=600,
                color="black",
                zorder=3,
                label=lab_label,
            )
            ax.set_xticks(np.arange(len(stresses)), [f"{s:g} kPa" for s in stresses])
            ax.set_ylabel(label)
            ax.set_title(f"gradation {g}")
        axes[0, col].legend(fontsize="small")
    fig.suptitle(
        "Preparation study\nreplicate means, 95 % intervals of the mean", fontsize="medium"
    )
    return fig
