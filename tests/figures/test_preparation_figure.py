"""The preparation study's figure: one bar per method and stress, the laboratory as ticks."""

import numpy as np
import pandas as pd

from rockshear.figures.preparation import preparation_figure


def test_one_bar_per_method_and_stress_with_eq1_and_lab_ticks_where_known():
    rows = []
    for method in ("radius_expansion", "deposit"):
        for sigma, lab in ((50.0, np.nan), (200.0, 2.01)):
            row = {"method": method, "gradation": "C", "normal_stress_kpa": sigma}
            for m in ("peak_kpa", "max_compression_mm"):
                row |= {f"{m}_mean": sigma * 2, f"{m}_ci95": 1.0}
            row |= {"eq1_peak_kpa": sigma * 1.5, "lab_max_compression_mm": lab}
            rows.append(row)
    fig = preparation_figure(pd.DataFrame(rows))
    peak, compression = fig.axes[0], fig.axes[1]
    assert len(peak.patches) == 4 and len(compression.patches) == 4
    heights = sorted(p.get_height() for p in peak.patches)
    assert heights == [100.0, 100.0, 400.0, 400.0]
    # eq. 1 at both stresses, the laboratory's compression only at 200 kPa
    assert len(peak.collections[-1].get_offsets()) == 2
    assert len(compression.collections[-1].get_offsets()) == 1
