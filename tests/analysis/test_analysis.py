"""Analysis functions against synthetic data with known answers."""

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from rockshear.analysis import strength as analysis
from rockshear.analysis.findings import findings
from rockshear.analysis.lab import (
    LabDataError,
    load_reference,
    read_lab_curves,
    read_study_reference,
)
from synthetic import (
    BOX_WIDTH,
    ROOT,
    STRAIN,
    STUDY,
    campaign,
    compression_then_dilation,
    one,
    softening_curve,
)


def test_constructed_curve_gives_its_peak_strain_at_peak_and_residual():
    ds = campaign(softening_curve(120e3, 0.02, 90e3))
    peaks = analysis.peak_strength(ds, smoothing_records=1)
    assert one(peaks["peak_shear_strength"]) == pytest.approx(120e3, rel=1e-9)
    assert one(peaks["strain_at_peak"]) == pytest.approx(0.02, abs=1e-9)
    # the 5-point box filter: the smoothed peak is the best mean of 5 consecutive raw points,
    # a little below the sharp peak, within a record of it
    smooth = analysis.peak_strength(ds, smoothing_records=5)
    window_means = np.convolve(ds["shear_stress"].values.ravel(), np.ones(5) / 5, "valid")
    assert one(smooth["peak_shear_strength"]) == pytest.approx(window_means.max(), rel=1e-12)
    assert one(smooth["peak_shear_strength"]) < 120e3
    assert one(smooth["strain_at_peak"]) == pytest.approx(0.02, abs=0.0011)
    # mean of the linear fall over the last 2 %: its value at 14 %
    expected = 120e3 + (90e3 - 120e3) * (0.14 - 0.02) / 0.13
    residual = analysis.residual_strength(ds, 0.02)
    assert one(residual) == pytest.approx(expected, rel=1e-3)


def test_smoothing_recovers_the_peak_of_a_noisy_curve_better_than_the_raw_maximum():
    rng = np.random.default_rng(3)
    clean = softening_curve(100e3, 0.03, 80e3)

    def noisy(g, sn, r, x):
        return clean(g, sn, r, x) + rng.normal(0.0, 4e3, x.size)

    ds = campaign(noisy)
    raw = one(analysis.peak_strength(ds, 1)["peak_shear_strength"])
    smooth = one(analysis.peak_strength(ds, 9)["peak_shear_strength"])
    assert abs(smooth - 100e3) < abs(raw - 100e3)
    assert smooth == pytest.approx(100e3, rel=0.03)


def test_residual_uses_the_end_each_run_reached():
    ds = campaign(lambda g, sn, r, x: np.where(x > 0.08, np.nan, np.where(x >= 0.06, 7e4, 1e5)))
    assert one(analysis.residual_strength(ds, 0.02)) == pytest.approx(7e4)


def test_dilation_gives_max_compression_critical_strain_and_dilation_angle():
    depth, critical, slope = 0.88e-3, 0.032, 0.12  # slope: m of rise per unit strain
    ds = campaign(
        softening_curve(1e5, 0.02, 8e4), compression_then_dilation(depth, critical, slope)
    )
    result = analysis.dilation(ds, smoothing_records=1, box_width=BOX_WIDTH)
    assert one(result["max_compression"]) == pytest.approx(depth, rel=1e-6)
    assert one(result["critical_shear_strain"]) == pytest.approx(critical, abs=1e-9)
    expected_angle = np.degrees(np.arctan(slope / BOX_WIDTH))
    assert one(result["peak_dilation_angle"]) == pytest.approx(expected_angle, rel=1e-6)


def test_a_specimen_that_never_compresses_has_zero_compression_and_critical_strain():
    ds = campaign(softening_curve(1e5, 0.02, 8e4), lambda g, sn, r, x: 0.05 * x)
    result = analysis.dilation(ds, smoothing_records=5, box_width=BOX_WIDTH)
    assert one(result["max_compression"]) == 0.0
    assert one(result["critical_shear_strain"]) == 0.0


def test_power_law_fit_with_noise_recovers_a_and_b():
    rng = np.random.default_rng(7)
    a, b = 5.211, 0.757
    sn = np.repeat([50.0, 100.0, 150.0, 200.0], 6)
    tau = a * sn**b * (1.0 + rng.normal(0.0, 0.01, sn.size))
    fit = analysis.fit_power_law(sn, tau)
    assert fit["a"] == pytest.approx(a, rel=0.15)
    assert fit["b"] == pytest.approx(b, abs=0.03)
    assert fit["r_squared"] > 0.98 and fit["points"] == sn.size
    exact = analysis.fit_power_law(sn, a * sn**b)
    assert exact["a"] == pytest.approx(a, rel=1e-6) and exact["b"] == pytest.approx(b, rel=1e-6)
    assert exact["r_squared"] == pytest.approx(1.0, abs=1e-12)


def test_apparent_friction_angle_is_45_degrees_when_strength_equals_normal_stress():
    assert analysis.apparent_friction_angle(100.0, 100.0) == pytest.approx(45.0)


def strength_of(a, b, noise=0.0, replicates=1, gradations=("A",), seed=1):
    """A strength table as analysis.strength_table makes it, from a power law."""
    rng = np.random.default_rng(seed)
    rows = []
    for g in gradations:
        for sn in (50.0, 100.0, 150.0, 200.0):
            for r in range(1, replicates + 1):
                peak = a[g] * sn ** b[g] * (1 + noise * rng.normal())
                rows.append(
                    {"gradation": g, "normal_stress_kpa": sn, "replicate": r, "peak_kpa": peak}
                )
    frame = pd.DataFrame(rows)
    frame["apparent_friction_angle_deg"] = analysis.apparent_friction_angle(
        frame["peak_kpa"], frame["normal_stress_kpa"]
    )
    return frame


def test_bootstrap_band_contains_the_true_envelope_and_needs_replicates():
    strength = strength_of({"A": 5.0}, {"A": 0.75}, noise=0.03, replicates=4)
    band = analysis.bootstrap_envelope(strength, samples=300, seed=2)
    truth = 5.0 * band["normal_stress_kpa"] ** 0.75
    inside = (band["lower_kpa"] <= truth) & (truth <= band["upper_kpa"])
    assert inside.mean() > 0.9
    assert (band["upper_kpa"] > band["lower_kpa"]).all()
    single = strength_of({"A": 5.0}, {"A": 0.75}, noise=0.03, replicates=1)
    assert analysis.bootstrap_envelope(single, samples=50).empty


def test_friction_angle_trend_falls_with_stress_when_b_is_below_one():
    strength = strength_of({"A": 5.211}, {"A": 0.757})
    fits = analysis.envelope_fits(strength, read_study_reference(STUDY))
    trend = analysis.friction_angle_trend(strength, fits)
    row = trend.iloc[0]
    assert row["slope_deg_per_kpa"] < 0
    # eq. 1 for A: atan(5.211 * 50^-0.243) = 55.0 degrees at 50 kPa
    assert row["envelope_angle_low_deg"] == pytest.approx(
        np.degrees(np.arctan(5.211 * 50**-0.243)), rel=1e-4
    )


def test_study_reference_holds_eq_1_and_the_200_kpa_dilation_values():
    ref = read_study_reference(STUDY)
    assert ref.kind == "fitted"
    assert ref.peak_strength_kpa("A", 200.0) == pytest.approx(5.211 * 200**0.757)
    dilation = ref.dilation.set_index("gradation")
    assert dilation.loc["C", "max_compression_mm"] == 2.01
    assert dilation.loc["B", "critical_shear_strain"] == pytest.approx(0.036)


def calibration_dataset(peaks_by_stiffness):
    stiffness = sorted(peaks_by_stiffness)
    stresses = [50.0, 100.0]
    tau = np.empty((len(stiffness), len(stresses), 1, len(STRAIN)))
    for i, k in enumerate(stiffness):
        for j, sn in enumerate(stresses):
            tau[i, j, 0] = softening_curve(peaks_by_stiffness[k](sn) * 1e3, 0.02, 50e3)(
                0, 0, 0, STRAIN
            )
    dims = ("stiffness", "normal_stress", "replicate", "shear_strain")
    return xr.Dataset(
        {"shear_stress": (dims, tau)},
        coords={
            "stiffness": stiffness,
            "normal_stress": stresses,
            "replicate": [1],
            "shear_strain": STRAIN,
        },
    )


def test_calibration_error_is_zero_for_the_stiffness_that_reproduces_eq_1():
    ref = read_study_reference(STUDY)

    def eq1(sn):
        return ref.peak_strength_kpa("C", sn)

    ds = calibration_dataset(
        {1e7: lambda sn: 0.5 * eq1(sn), 1e8: eq1, 1e9: lambda sn: 1.3 * eq1(sn)}
    )
    errors = analysis.calibration_error(ds, ref, "C", smoothing_records=1)
    assert errors["peak_rms_relative_error"].tolist() == pytest.approx([0.5, 0.0, 0.3], abs=1e-9)
    choice = analysis.select_stiffness(errors)
    assert choice["stiffness"] == 1e8 and choice["method"] == "best sweep point"


def test_refinement_finds_the_vertex_of_a_parabolic_error_in_log_stiffness():
    k = np.array([1e7, 5e7, 1e8, 5e8, 1e9])
    error = (np.log10(k) - np.log10(7e7)) ** 2  # minimum at 7e7, between 5e7 and 1e8
    errors = pd.DataFrame({"stiffness": k, "peak_rms_relative_error": error})
    assert analysis.select_stiffness(errors)["stiffness"] == 5e7  # the nearer sweep point
    refined = analysis.select_stiffness(errors, refine=True)
    assert refined["stiffness"] == pytest.approx(7e7, rel=1e-2)
    at_end = pd.DataFrame({"stiffness": k, "peak_rms_relative_error": np.log10(k)})
    assert analysis.select_stiffness(at_end, refine=True)["stiffness"] == 1e7


def test_lab_curves_csv_errors_name_the_line_and_column(tmp_path):
    header = "gradation,normal_stress_kpa,shear_strain,shear_stress_kpa,vertical_displacement_mm\n"
    bad_number = tmp_path / "bad.csv"
    bad_number.write_text(header + "A,50,0.0,0,0\nA,50,0.01,forty,0\n")
    with pytest.raises(LabDataError, match=r"bad.csv:3: column 4 \(shear_stress_kpa\)"):
        read_lab_curves(bad_number)
    missing = tmp_path / "missing.csv"
    missing.write_text("gradation,normal_stress_kpa,shear_strain\nA,50,0.0\n")
    with pytest.raises(LabDataError, match=r"missing.csv:1: missing column"):
        read_lab_curves(missing)
    backwards = tmp_path / "backwards.csv"
    backwards.write_text(header + "A,50,0.02,10,0\nA,50,0.01,12,0\n")
    with pytest.raises(LabDataError, match=r"backwards.csv:3: column 3 \(shear_strain\)"):
        read_lab_curves(backwards)
    with pytest.raises(LabDataError, match="analysis.lab_curves: file not found"):
        read_lab_curves(tmp_path / "none.csv")


def test_user_curves_replace_the_fitted_values(tmp_path):
    rows = ["gradation,normal_stress_kpa,shear_strain,shear_stress_kpa,vertical_displacement_mm"]
    for sn in (50.0, 100.0, 200.0):
        peak = 4.0 * sn**0.8
        tau = softening_curve(peak, 0.03, 0.8 * peak)(0, 0, 0, STRAIN)
        dz = compression_then_dilation(0.5e-3, 0.04, 0.1)(0, 0, 0, STRAIN) * 1e3
        rows += [f"A,{sn},{x},{t},{z}" for x, t, z in zip(STRAIN, tau, dz, strict=True)]
    path = tmp_path / "curves.csv"
    path.write_text("\n".join(rows) + "\n")
    ref = load_reference(STUDY, path, smoothing_records=1, box_width=BOX_WIDTH)
    assert ref.kind == "measured for A, else fitted"
    untested = ref.envelopes.set_index("gradation").loc["B"]  # no curves: eq. 1 stays
    assert untested["a"] == 7.274 and untested["kind"] == "fitted"
    envelope = ref.envelopes.set_index("gradation").loc["A"]
    assert envelope["kind"] == "measured"
    assert envelope["a"] == pytest.approx(4.0, rel=1e-3) and envelope["b"] == pytest.approx(
        0.8, rel=1e-3
    )
    measured = ref.dilation[ref.dilation["gradation"] == "A"]
    assert measured["max_compression_mm"].tolist() == pytest.approx([0.5] * 3, rel=1e-6)
    assert measured["critical_shear_strain"].tolist() == pytest.approx([0.04] * 3, abs=1e-9)


def test_findings_report_what_the_numbers_give():
    a = {"A": 5.2, "B": 7.3, "C": 6.7}
    b = {"A": 0.757, "B": 0.713, "C": 0.778}
    strength = strength_of(a, b, gradations=("A", "B", "C"))
    ref = read_study_reference(STUDY)
    fits = analysis.envelope_fits(strength, ref)
    dil = strength[["gradation", "normal_stress_kpa", "replicate"]].copy()
    dil["max_compression_mm"] = 0.0  # no compression at all
    dil["critical_shear_strain"] = 0.0
    dil["final_vertical_displacement_mm"] = 20.0 - dil["normal_stress_kpa"] / 50.0
    table = findings(strength, fits, dil, None, ref, ["A", "B", "C"]).set_index("finding")
    assert table.loc["shear strength grows with normal stress", "verdict"] == "holds"
    assert (
        table.loc["strength envelope is a power law tau = a sn^b (R^2 >= 0.95)", "verdict"]
        == "holds"
    )
    assert table.loc["compression first, then dilation", "verdict"] == "does not hold"
    assert table.loc["less dilation at higher normal stress", "verdict"] == "holds"
    assert table.loc["shear strength grows with particle size", "verdict"] == "holds"
    size_angle = table.loc["apparent friction angle falls with particle size (the study's text)"]
    assert size_angle["verdict"] == "does not hold"
    assert "disagree" in size_angle["laboratory"]


def test_stiffness_findings_follow_the_fitted_trend_not_every_step():
    strength = strength_of({"A": 5.2}, {"A": 0.757})
    ref = read_study_reference(STUDY)
    fits = analysis.envelope_fits(strength, ref)
    dil = strength[["gradation", "normal_stress_kpa", "replicate"]].assign(
        max_compression_mm=0.5, critical_shear_strain=0.03, final_vertical_displacement_mm=5.0
    )
    rows = []
    for k, peak, strain in (
        (1e7, 100, 0.05),
        (1e8, 140, 0.03),
        (3e8, 135, 0.035),
        (1e9, 180, 0.02),
    ):
        rows.append(
            {
                "stiffness": k,
                "normal_stress_kpa": 50.0,
                "replicate": 1,
                "peak_kpa": peak,  # rises overall, with one step down
                "strain_at_peak": strain,
                "initial_slope_kpa": 1e3 / strain,
            }
        )
    calibration = pd.DataFrame(rows)
    table = findings(strength, fits, dil, calibration, ref, ["A"]).set_index("finding")
    assert table.loc["stiffness raises the peak strength (fitted trend)", "verdict"] == "holds"
    assert table.loc["stiffness lowers the strain at peak (fitted trend)", "verdict"] == "holds"
    flat = calibration.assign(strain_at_peak=calibration["strain_at_peak"][::-1].values)
    table = findings(strength, fits, dil, flat, ref, ["A"]).set_index("finding")
    assert table.loc["stiffness lowers the strain at peak (fitted trend)", "verdict"] == (
        "does not hold"
    )


def test_curve_rmse_is_zero_for_the_stiffness_whose_curves_match_the_laboratory(tmp_path):
    def peak(sn):
        return 3.0 * sn**0.8

    rows = ["gradation,normal_stress_kpa,shear_strain,shear_stress_kpa,vertical_displacement_mm"]
    for sn in (50.0, 100.0):
        tau = softening_curve(peak(sn) * 1e3, 0.02, 50e3)(0, 0, 0, STRAIN) / 1e3
        rows += [f"C,{sn},{x},{t},0.0" for x, t in zip(STRAIN, tau, strict=True)]
    path = tmp_path / "curves.csv"
    path.write_text("\n".join(rows) + "\n")
    ref = load_reference(STUDY, path, smoothing_records=1, box_width=BOX_WIDTH)
    ds = calibration_dataset({1e7: lambda sn: 0.8 * peak(sn), 1e8: peak})
    errors = analysis.calibration_error(ds, ref, "C", smoothing_records=1).set_index("stiffness")
    assert errors.loc[1e8, "curve_rmse_kpa"] == pytest.approx(0.0, abs=1e-6)
    assert errors.loc[1e7, "curve_rmse_kpa"] > 1.0
    assert errors.loc[1e8, "peak_rms_relative_error"] == pytest.approx(0.0, abs=1e-3)


def test_the_shipped_example_curves_follow_the_documented_format():
    frame = read_lab_curves(ROOT / "resources/lab/example_curves.csv")
    assert set(frame["normal_stress_kpa"]) == {50.0, 200.0}
    assert frame.groupby("normal_stress_kpa")["shear_strain"].is_monotonic_increasing.all()


def test_envelope_standard_errors_and_bootstrap_interval_cover_the_true_parameters():
    strength = strength_of({"A": 5.0}, {"A": 0.75}, noise=0.03, replicates=4)
    fit = analysis.envelope_fits(strength, read_study_reference(STUDY), 400).iloc[0]
    assert 0 < fit["a_se"] < 1.0 and 0 < fit["b_se"] < 0.05
    assert abs(fit["b"] - 0.75) < 3 * fit["b_se"]
    assert fit["a_low"] <= 5.0 <= fit["a_high"] and fit["b_low"] <= 0.75 <= fit["b_high"]
    single = strength_of({"A": 5.0}, {"A": 0.75}, noise=0.03, replicates=1)
    no_replicates = analysis.envelope_fits(single, read_study_reference(STUDY), 50).iloc[0]
    assert np.isfinite(no_replicates["a_se"]) and np.isnan(no_replicates["a_low"])
    exact = analysis.fit_power_law([50.0, 100.0], [100.0, 150.0])  # two points: no spread
    assert np.isnan(exact["a_se"]) and exact["normal_stresses"] == 2


def test_power_law_finding_through_two_stresses_is_not_tested():
    strength = strength_of({"A": 5.2}, {"A": 0.757}, noise=0.05, replicates=2)
    strength = strength[strength["normal_stress_kpa"].isin([50.0, 100.0])]
    ref = read_study_reference(STUDY)
    fits = analysis.envelope_fits(strength, ref, 50)
    dil = strength[["gradation", "normal_stress_kpa", "replicate"]].copy()
    dil["max_compression_mm"] = 0.5
    dil["critical_shear_strain"] = 0.01
    dil["final_vertical_displacement_mm"] = 1.0
    table = findings(strength, fits, dil, None, ref, ["A"]).set_index("finding")
    verdict = table.loc["strength envelope is a power law tau = a sn^b (R^2 >= 0.95)", "verdict"]
    assert verdict == "not tested (fewer than 3 normal stresses)"


def test_size_findings_of_a_single_gradation_are_not_tested():
    strength = strength_of({"A": 5.2}, {"A": 0.757})
    ref = read_study_reference(STUDY)
    fits = analysis.envelope_fits(strength, ref, 50)
    dil = strength[["gradation", "normal_stress_kpa", "replicate"]].copy()
    dil["max_compression_mm"] = 0.5
    dil["critical_shear_strain"] = 0.01
    dil["final_vertical_displacement_mm"] = 1.0
    table = findings(strength, fits, dil, None, ref, ["A", "B", "C"]).set_index("finding")
    sized = [f for f in table.index if "particle size" in f]
    assert len(sized) == 4
    for finding in sized:
        assert table.loc[finding, "verdict"].startswith("not tested (one gradation"), finding
    assert table.loc["shear strength grows with normal stress", "verdict"] == "holds"


def test_a_failed_run_leaves_the_calibration_error_once_excluded():
    """A wedged run (a peak far above eq. 1, marked failed) decides the choice until
    analysis.exclude_failed takes it out; the other replicate then decides."""
    from rockshear.analysis.aggregate import passed_runs

    ref = read_study_reference(STUDY)

    def eq1(sn):
        return ref.peak_strength_kpa("C", sn)

    one_seed = calibration_dataset({1e7: lambda sn: 1.2 * eq1(sn), 1e8: eq1})
    ds = xr.concat([one_seed, one_seed.assign_coords(replicate=[2])], "replicate")
    ds["shear_stress"].loc[{"stiffness": 1e8, "replicate": 2}] *= 5.0  # the wedge
    quality = np.full((2, 2, 2), "passed", dtype=object)
    quality[1, :, 1] = "failed: base load ratio at the peak 9.6 > 1.5"
    ds["quality"] = (("stiffness", "normal_stress", "replicate"), quality.astype(str))
    everything = analysis.calibration_error(ds, ref, "C", smoothing_records=1)
    assert analysis.select_stiffness(everything)["stiffness"] == 1e7
    passed = passed_runs(ds)
    assert passed.attrs["excluded_runs"] == 2
    errors = analysis.calibration_error(passed, ref, "C", smoothing_records=1)
    assert errors["peak_rms_relative_error"].tolist() == pytest.approx([0.2, 0.0], abs=1e-9)
    assert analysis.select_stiffness(errors)["stiffness"] == 1e8
