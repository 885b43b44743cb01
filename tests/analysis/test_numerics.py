"""The numerics study's comparison: a setting keeps the answers only when every mean change
is inside the reference's seed-to-seed 95 % interval and the energy balance holds."""

import numpy as np
import pandas as pd
import pytest

from rockshear.analysis.numerics import MEASURES, compare_settings, markdown_table

PEAKS = [100.0, 110.0, 90.0, 105.0]  # reference seeds: mean 101.25, 95 % half-width 13.6


def runs(shift=0.0, energy=1e-4, wedged_seed=None, factor=1.0, ringing_seed=None):
    rows = []
    for safety, offset in ((0.5, 0.0), (factor, shift)):
        for seed, peak in enumerate(PEAKS, start=1):
            rows.append(
                {
                    "gradation": "A",
                    "normal_stress_kpa": 50.0,
                    "seed": seed,
                    "time_step_safety": safety,
                    "shear_velocity": 0.025,
                    "peak_kpa": peak + offset + (0.5 * seed if safety != 0.5 else 0.0),
                    "max_compression_mm": 0.0,
                    "strain_at_max_compression": 0.0,
                    "final_dilation_mm": 20.0 + seed,
                    "energy_balance_error": energy if safety != 0.5 else 1e-5,
                    "steps": 1000 if safety == 0.5 else int(1000 * 0.5 / safety),
                    "wedged": seed == wedged_seed and safety != 0.5,
                    "consolidation_converged": not (seed == ringing_seed and safety != 0.5),
                }
            )
    return pd.DataFrame(rows)


def setting(table, safety):
    return table.set_index("time_step_safety").loc[safety]


def test_reference_against_itself_keeps_everything():
    row = setting(compare_settings(runs(), (0.5, 0.025)), 0.5)
    for m in MEASURES:
        assert row[f"{m}_change"] == 0.0
    assert row["keeps_answers"]
    assert row["peak_kpa_reference_ci95"] == pytest.approx(13.6, abs=0.1)


def test_a_small_change_is_kept_and_a_large_one_is_not():
    small = setting(compare_settings(runs(shift=5.0), (0.5, 0.025)), 1.0)
    assert small["peak_kpa_change"] == pytest.approx(5.0 + 1.25)
    assert small["keeps_answers"]
    assert small["steps_ratio"] == pytest.approx(0.5)
    large = setting(compare_settings(runs(shift=20.0), (0.5, 0.025)), 1.0)
    assert not large["keeps_answers"]


def test_energy_balance_over_one_percent_is_not_kept():
    row = setting(compare_settings(runs(energy=0.02), (0.5, 0.025)), 1.0)
    assert not row["keeps_answers"]


def test_a_consolidation_that_never_comes_to_rest_is_not_kept():
    # same answers, but one packing rang under the plate for the whole consolidation
    row = setting(compare_settings(runs(ringing_seed=3), (0.5, 0.025)), 1.0)
    assert row["consolidated"] == 3
    assert not row["keeps_answers"]
    assert setting(compare_settings(runs(), (0.5, 0.025)), 1.0)["keeps_answers"]


def test_a_wedged_seed_leaves_both_settings_of_that_seed_out():
    table = runs(wedged_seed=2)
    table.loc[(table.seed == 2) & (table.time_step_safety == 1.0), "peak_kpa"] = 2000.0
    row = setting(compare_settings(table, (0.5, 0.025)), 1.0)
    assert row["unwedged"] == 3 and row["seeds"] == 4
    expected = np.mean([100.0 + 0.5, 90.0 + 1.5, 105.0 + 2.0]) - np.mean([100.0, 90.0, 105.0])
    assert row["peak_kpa_change"] == pytest.approx(expected)
    assert row["keeps_answers"]


def test_markdown_has_a_row_per_setting():
    text = markdown_table(compare_settings(runs(), (0.5, 0.025)))
    assert text.count("\n| A | 50 |") == 2


def test_a_dilation_change_alone_fails_and_is_named():
    # the peaks unchanged, the dilation at the end 5 mm more than the seeds' interval allows
    table = runs()
    table.loc[table.time_step_safety == 1.0, "final_dilation_mm"] += 5.0
    row = setting(compare_settings(table, (0.5, 0.025)), 1.0)
    assert row["peak_kpa_within"] and row["max_compression_mm_within"]
    assert not row["final_dilation_mm_within"]
    assert not row["keeps_answers"]
    assert "| no (dilation) |" in markdown_table(compare_settings(table, (0.5, 0.025)))


def test_the_table_names_every_failure():
    table = runs(shift=20.0, energy=0.02, ringing_seed=3)
    text = markdown_table(compare_settings(table, (0.5, 0.025)))
    assert "| no (peak, energy, rest) |" in text
    assert text.count("| yes |") == 1  # the reference against itself
