"""The replicate counts: the 95 % interval of a mean (Student's t) and the fewest seeds whose
interval lies within a relative band, against values worked out by hand; and the scatter
table built from a strength table with failed runs."""

import numpy as np
import pandas as pd
import pytest

from rockshear.analysis.intervals import MOST_SEEDS, half_width, seeds_for_band
from rockshear.analysis.replicates import replicate_scatter


def test_half_width_is_t_times_the_standard_error():
    # mean 100, sd 10 (ddof 1), n 4: t(0.975, 3) = 3.1824, 3.1824 * 10 / 2
    values = [90.0, 100.0, 100.0, 110.0]
    sd = np.std(values, ddof=1)
    assert half_width(values) == pytest.approx(3.182446 * sd / 2.0, rel=1e-6)
    assert np.isnan(half_width([5.0]))


@pytest.mark.parametrize(
    "cv, band, seeds",
    [
        # t(n-1) cv / sqrt(n) <= band; by hand from t tables:
        (0.10, 0.10, 7),  # n = 6: 2.571 / 2.449 = 1.050 > 1; n = 7: 2.447 / 2.646 = 0.925
        (0.05, 0.10, 4),  # n = 3: 4.303 * 0.5 / 1.732 = 1.242; n = 4: 3.182 * 0.5 / 2 = 0.796
        (0.30, 0.10, 38),  # large n: about (1.96 * 3)^2 = 34.6, t raises it to 38
        (0.0, 0.10, 2),
    ],
)
def test_seeds_for_band_against_hand_values(cv, band, seeds):
    assert seeds_for_band(cv, band) == seeds


def test_seeds_for_band_is_the_first_count_inside_the_band():
    from scipy import stats

    n = seeds_for_band(0.3, 0.1)
    inside = [stats.t.ppf(0.975, k - 1) * 0.3 / np.sqrt(k) <= 0.1 for k in (n - 1, n)]
    assert inside == [False, True]
    assert seeds_for_band(100.0, 0.01) == MOST_SEEDS + 1
    assert np.isnan(seeds_for_band(np.nan, 0.1))


def strength(rows):
    return pd.DataFrame(rows, columns=["gradation", "normal_stress_kpa", "peak_kpa", "quality"])


def test_scatter_table_counts_all_and_passing_runs():
    failed = "failed: base load ratio at the peak 3.1 > 1.5"
    table = replicate_scatter(
        strength(
            [
                ("A", 50.0, 90.0, "passed"),
                ("A", 50.0, 110.0, "passed"),
                ("A", 50.0, 100.0, "passed"),
                ("A", 50.0, 300.0, failed),
                ("A", 200.0, 400.0, "passed"),
                ("A", 200.0, 410.0, "passed"),
            ]
        ),
        band=0.10,
    ).set_index("normal_stress_kpa")
    low = table.loc[50.0]
    assert low["runs"] == 4 and low["mean_kpa"] == pytest.approx(150.0)
    assert low["passed_runs"] == 3 and low["passed_mean_kpa"] == pytest.approx(100.0)
    assert low["passed_cv"] == pytest.approx(0.1)
    assert low["passed_ci95_relative"] == pytest.approx(4.302653 * 0.1 / np.sqrt(3), rel=1e-6)
    assert low["passed_seeds_for_band"] == 7
    # a quarter of the seeds fail: 7 passing seeds take ceil(7 / 0.75) = 10
    assert low["passed_share"] == pytest.approx(0.75)
    assert low["seeds_for_band_excluding_failed"] == 10
    assert low["seeds_for_band"] == seeds_for_band(low["cv"], 0.10) > 10
    high = table.loc[200.0]
    # cv 0.0175: n = 2 gives 12.706 * 0.0175 / 1.414 = 0.157 > 0.1, n = 3 gives 0.043
    assert high["seeds_for_band_excluding_failed"] == high["passed_seeds_for_band"] == 3
    # the gradation needs what its worst stress needs
    assert set(table["gradation_seeds_for_band_excluding_failed"]) == {10}
    assert table["band"].eq(0.10).all()


def test_a_stress_with_one_run_leaves_the_gradation_count_unknown():
    table = replicate_scatter(
        strength(
            [
                ("B", 50.0, 100.0, "passed"),
                ("B", 200.0, 400.0, "passed"),
                ("B", 200.0, 420.0, "passed"),
            ]
        )
    )
    assert np.isnan(table["cv"].iloc[0])
    assert table["gradation_seeds_for_band"].isna().all()
