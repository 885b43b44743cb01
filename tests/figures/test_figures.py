"""The curve figures draw from synthetic datasets, with units on every axis."""

import re

import matplotlib
import numpy as np
import pytest
import xarray as xr

from rockshear.analysis import strength as analysis
from rockshear.analysis.aggregate import passed_runs, with_quality
from rockshear.analysis.lab import read_study_reference
from rockshear.figures import curves
from synthetic import STRAIN, STUDY, softening_curve

matplotlib.use("Agg")
UNIT = re.compile(r"\(.+\)")


@pytest.fixture(scope="module")
def campaign():
    gradations, stresses = ["A", "B"], [50.0, 100.0, 200.0]
    shape = (2, 3, 2, len(STRAIN))
    tau, dz, sigma = np.empty(shape), np.empty(shape), np.empty(shape)
    for i in range(2):
        for j, sn in enumerate(stresses):
            for r in range(2):
                peak = (5.0 + i) * sn**0.75 * 1e3 * (1 + 0.02 * r)
                tau[i, j, r] = softening_curve(peak, 0.02, 0.8 * peak)(0, 0, 0, STRAIN)
                dz[i, j, r] = 0.05 * STRAIN - 0.001 * np.sin(np.pi * np.minimum(STRAIN / 0.04, 1))
                sigma[i, j, r] = sn * 1e3
    dims = ("gradation", "normal_stress", "replicate", "shear_strain")
    return xr.Dataset(
        {
            "shear_stress": (dims, tau),
            "vertical_displacement": (dims, dz),
            "measured_normal_stress": (dims, sigma),
        },
        coords={
            "gradation": gradations,
            "normal_stress": stresses,
            "replicate": [1, 2],
            "shear_strain": STRAIN,
        },
    )


def assert_labelled(figure):
    axes = [ax for ax in figure.axes if ax.get_visible()]
    assert axes
    for ax in axes:
        assert UNIT.search(ax.get_xlabel()), ax.get_xlabel()
    assert any(UNIT.search(ax.get_ylabel()) for ax in axes)
    assert all(ax.lines or ax.collections for ax in axes)


def test_curve_figures_draw_with_units(campaign, tmp_path):
    reference = read_study_reference(STUDY)
    strength = analysis.strength_table(campaign, 5, 0.02)
    fits = analysis.envelope_fits(strength, reference)
    bands = analysis.bootstrap_envelope(strength, samples=50)
    assert not bands.empty  # two replicates: the band is drawn
    calibration = campaign.isel(gradation=0, drop=True).expand_dims(stiffness=[1e7, 1e8])
    figures = [
        curves.fig03_stress_strain(campaign),
        curves.fig04_envelopes(strength, fits, bands, reference),
        curves.fig05_friction_angles(strength, fits, reference),
        curves.fig06_vertical_displacement(campaign, reference),
        curves.fig10_normal_stress(campaign),
        curves.fig11_stiffness_sweep(calibration, reference, "C"),
        curves.fig12_dem_vs_lab(campaign, reference),
    ]
    for k, figure in enumerate(figures):
        assert_labelled(figure)
        figure.savefig(tmp_path / f"{k}.png", dpi=50)
    assert figures[1].axes[0].collections  # the bootstrap band


def test_series_colours_stay_apart_and_printable_in_grey():
    rgb = np.array([curves.colour(k, 5)[:3] for k in range(5)])
    grey = rgb @ [0.299, 0.587, 0.114]  # the grey a printer makes of each colour
    assert np.all(np.diff(grey) > 0.08)  # distinct
    assert grey.max() < 0.8  # still visible on white paper


def test_envelope_legend_gives_standard_errors_and_bootstrap_intervals(campaign):
    reference = read_study_reference(STUDY)
    strength = analysis.strength_table(campaign, 5, 0.02)
    fits = analysis.envelope_fits(strength, reference, 50)
    figure = curves.fig04_envelopes(
        strength, fits, analysis.bootstrap_envelope(strength, 50), reference
    )
    labels = [t.get_text() for t in figure.axes[0].get_legend().get_texts()]
    fit_labels = [t for t in labels if t.startswith("fit ")]
    assert len(fit_labels) == 2
    assert all("\u00b1" in t and re.search(r"\[[-\d.]+, [-\d.]+\]", t) for t in fit_labels)


def test_laboratory_compression_marker_only_at_a_stress_the_runs_have(campaign):
    reference = read_study_reference(STUDY)  # quotes the compression at 200 kPa

    def lab_markers(ds):
        figure = curves.fig06_vertical_displacement(ds, reference)
        return [line for ax in figure.axes for line in ax.lines if line.get_marker() == "x"]

    assert lab_markers(campaign)  # 50, 100 and 200 kPa: shown at 200
    low = campaign.sel(normal_stress=[50.0, 100.0])
    assert lab_markers(low) == []
    title = curves.fig06_vertical_displacement(low, reference).get_suptitle()
    assert "not shown" in " ".join(title.split())  # wrapped to the figure's width


def test_dem_against_laboratory_figure_has_an_overall_title(campaign):
    figure = curves.fig12_dem_vs_lab(campaign, read_study_reference(STUDY))
    assert "laboratory" in figure.get_suptitle()


def test_fast_shearing_is_stamped_a_smoke_test(campaign):
    from rockshear.figures import notes

    slow = campaign.assign(inertial_number=(("gradation",), [2e-4, 5e-4]))
    fast = campaign.assign(inertial_number=(("gradation",), [2e-4, 4.2e-3]))
    assert notes.largest_inertial_number(fast) == pytest.approx(4.2e-3)
    run = xr.Dataset(attrs={"inertial_number": 3e-3})
    assert notes.largest_inertial_number(slow, run) == pytest.approx(3e-3)
    for ds, stamped in ((slow, False), (fast, True)):
        figure = curves.fig03_stress_strain(ds)
        assert notes.mark_smoke_test(figure, notes.largest_inertial_number(ds)) is stamped
        texts = " ".join(t.get_text() for t in figure.texts)
        assert ("smoke test, not results" in texts) is stamped
        assert ("inertial number 0.0042 > 0.001" in figure.get_supxlabel()) is stamped


def _with_one_failed_run(campaign):
    """The campaign with run (B, 100 kPa, replicate 2) failed, the others passed."""
    quality = np.full((2, 3, 2), "passed", dtype=object)
    quality[1, 1, 1] = "failed: normal stress error mean 0.09 > 0.02"
    dims = ("gradation", "normal_stress", "replicate")
    return campaign.assign(quality=(dims, quality.astype(str)))


def _dem_curves(ax):
    """The DEM curves of a panel: labelled "<stress> kPa..." (not the lab, not targets)."""
    return [line for line in ax.lines if line.get_label().split(",")[0].endswith(" kPa")]


def test_a_failed_run_is_drawn_dashed_and_the_figure_says_so(campaign):
    marked = _with_one_failed_run(campaign)
    reference = read_study_reference(STUDY)
    for draw in (
        curves.fig03_stress_strain,
        lambda ds: curves.fig06_vertical_displacement(ds, reference),
        curves.fig10_normal_stress,
    ):
        figure = draw(marked)
        a, b = figure.axes[:2]
        assert [line.get_linestyle() for line in _dem_curves(b)].count("--") == 1
        dashed = next(line for line in _dem_curves(b) if line.get_linestyle() == "--")
        assert dashed.get_label() == "100 kPa, 1 of 2 failed"
        assert "--" not in [line.get_linestyle() for line in _dem_curves(a)]
        assert "dashed: failed a quality gate" in figure.get_supxlabel()
        legend = [t.get_text() for t in b.get_legend().get_texts()]
        assert "100 kPa, 1 of 2 failed" in legend
        # without quality, or all passed: nothing dashed, no note
        for ds in (campaign, marked.assign(quality=marked["quality"].where(False, "passed"))):
            plain = draw(ds)
            styles = [line.get_linestyle() for ax in plain.axes for line in _dem_curves(ax)]
            assert len(styles) == 6 and "--" not in styles
            assert "failed" not in plain.get_supxlabel()
    titles = [ax.get_title() for ax in curves.fig12_dem_vs_lab(marked, reference).axes]
    assert "B, 100 kPa, 1 of 2 failed" in titles


def test_left_out_runs_leave_the_mean_curve_to_the_passed_ones(campaign):
    # replicate 2 of (B, 100 kPa) peaks 2 % above replicate 1 and fails: left out, the
    # drawn curve is replicate 1's alone, solid, and the legend and the note count it out
    marked = passed_runs(_with_one_failed_run(campaign))
    figure = curves.fig03_stress_strain(marked)
    b = figure.axes[1]
    curve = next(line for line in _dem_curves(b) if line.get_label().startswith("100 kPa"))
    alone = campaign["shear_stress"].sel(gradation="B", normal_stress=100.0, replicate=1)
    np.testing.assert_allclose(curve.get_ydata(), alone.values / 1e3)
    assert curve.get_linestyle() != "--"
    assert curve.get_label() == "100 kPa, 1 of 2 left out"
    assert "1 of 12 runs failed one and are left out" in figure.get_supxlabel()
    titles = [
        ax.get_title() for ax in curves.fig12_dem_vs_lab(marked, read_study_reference(STUDY)).axes
    ]
    assert "B, 100 kPa, 1 of 2 left out" in titles


def test_failed_runs_are_open_markers_in_the_strength_figures(campaign):
    reference = read_study_reference(STUDY)
    marked = _with_one_failed_run(campaign)
    strength = analysis.strength_table(marked, 5, 0.02)
    fits = analysis.envelope_fits(strength, reference)
    strength = with_quality(strength, marked)
    for figure in (
        curves.fig04_envelopes(
            strength, fits, analysis.bootstrap_envelope(strength, 20), reference
        ),
        curves.fig05_friction_angles(strength, fits, reference),
    ):
        ax = figure.axes[0]
        open_markers = [line for line in ax.lines if line.get_markerfacecolor() == "none"]
        assert len(open_markers) == 1 and len(open_markers[0].get_xdata()) == 1
        assert open_markers[0].get_xdata()[0] == 100.0
        assert open_markers[0].get_label() == "DEM B: open, failed a quality gate"
        legend = [t.get_text() for t in ax.get_legend().get_texts()]
        assert "DEM B: open, failed a quality gate" in legend
