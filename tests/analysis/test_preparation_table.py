"""The preparation study's cells: replicate statistics next to eq. 1 and the laboratory."""

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from rockshear.analysis.lab import read_study_reference
from rockshear.analysis.preparation import ROW_COLUMNS, preparation_table

STUDY = "resources/lab/study_2014.yaml"


def rows(peaks, method="deposit", gradation="C", sigma=200.0):
    frame = pd.DataFrame({c: np.linspace(1.0, 2.0, len(peaks)) for c in ROW_COLUMNS})
    frame["peak_kpa"] = peaks
    frame["method"], frame["gradation"], frame["normal_stress_kpa"] = method, gradation, sigma
    frame["replicate"] = np.arange(1, len(peaks) + 1)
    return frame


def test_cell_mean_sd_and_t_interval_of_the_replicates():
    peaks = [400.0, 440.0, 470.0]
    cell = preparation_table(rows(peaks), read_study_reference(STUDY)).iloc[0]
    assert cell["replicates"] == 3
    assert cell["peak_kpa_mean"] == pytest.approx(np.mean(peaks))
    assert cell["peak_kpa_sd"] == pytest.approx(np.std(peaks, ddof=1))
    half = stats.t.ppf(0.975, 2) * np.std(peaks, ddof=1) / np.sqrt(3)
    assert cell["peak_kpa_ci95"] == pytest.approx(half)


def test_cell_carries_eq1_and_the_laboratory_compression_at_200_kpa_only():
    reference = read_study_reference(STUDY)
    table = preparation_table(
        pd.concat([rows([300.0, 320.0], sigma=200.0), rows([150.0, 160.0], sigma=50.0)]),
        reference,
    ).set_index("normal_stress_kpa")
    assert table.loc[200.0, "eq1_peak_kpa"] == pytest.approx(6.654 * 200.0**0.778)
    assert table.loc[200.0, "lab_max_compression_mm"] == pytest.approx(2.01)
    assert np.isnan(table.loc[50.0, "lab_max_compression_mm"])
    assert table.loc[200.0, "peak_error"] == pytest.approx(310.0 / (6.654 * 200.0**0.778) - 1)


def test_one_replicate_has_no_spread():
    cell = preparation_table(rows([400.0]), read_study_reference(STUDY)).iloc[0]
    assert np.isnan(cell["peak_kpa_sd"]) and np.isnan(cell["peak_kpa_ci95"])


def test_the_calibrated_density_is_the_sweep_point_nearest_the_laboratory_compression():
    frame = pd.DataFrame(
        {
            "dry_density": [1500.0, 1500.0, 1400.0, 1400.0, 1300.0, 1300.0],
            "replicate": [1, 2] * 3,
            "porosity": [0.434, 0.434, 0.472, 0.472, 0.51, 0.51],
            "max_compression_mm": [0.0, 0.1, 1.5, 2.3, 3.5, 4.5],
            "peak_kpa": 400.0,
            "final_dilation_mm": 20.0,
        }
    )
    from rockshear.analysis.preparation import select_density

    table, choice = select_density(frame, 2.01)
    assert choice["dry_density"] == 1400.0  # mean 1.9 mm: 0.11 from 2.01, against 1.96, 1.99
    assert table.set_index("dry_density").loc[1300.0, "max_compression_mm"] == pytest.approx(4.0)
    assert "departure from the study" in choice["label"]


def test_a_sweep_where_nothing_compresses_is_not_a_calibration():
    from rockshear.analysis.preparation import select_density

    frame = pd.DataFrame(
        {
            "dry_density": [1450.0, 1400.0],
            "replicate": [1, 1],
            "porosity": [0.45, 0.47],
            "max_compression_mm": [0.0, 0.0],
            "peak_kpa": 400.0,
            "final_dilation_mm": 20.0,
        }
    )
    _, choice = select_density(frame, 2.01)
    assert choice["calibrated"] is False and "no swept density compresses" in choice["reason"]
