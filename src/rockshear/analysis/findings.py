"""The study's conclusions, each tested against this campaign's numbers.

Every finding is a set of comparisons (one per gradation, stress or stiffness); it "holds"
when all of them do, "does not hold" when none does, and "partly (k of n)" otherwise. The
evidence column gives the numbers, the laboratory column what the study's values say.
Orderings over a few points (stresses, gradations) must be strictly monotonic; the claims
about a trend (the friction angle against sigma_n, the effects of stiffness) are judged by
the sign of the least-squares slope (against sigma_n, or log10 of the stiffness), because
single runs fluctuate.
"""

import numpy as np
import pandas as pd

from .strength import apparent_friction_angle

MIN_STRESSES_FOR_POWER_LAW = 3
ONE_GRADATION = "not tested (one gradation: a size effect needs two)"


def _distinct_stresses(dem_fits, strength):
    """Per DEM fit row: the distinct normal stresses its gradation was fitted through."""
    if "normal_stresses" in dem_fits:
        return dem_fits["normal_stresses"].to_numpy(dtype=float)
    counts = strength.groupby("gradation")["normal_stress_kpa"].nunique()
    return dem_fits["gradation"].map(counts).to_numpy(dtype=float)


def _with_se(value, se, fmt):
    """'5.21 +/- 0.31' (the standard error), or the value alone when it has none."""
    return fmt.format(value) + (f" +/- {fmt.format(se)}" if np.isfinite(se) else "")


def _verdict(checks, untested="not tested (no data)"):
    checks = [bool(c) for c in checks]
    if not checks:
        return untested
    if all(checks):
        return "holds"
    if not any(checks):
        return "does not hold"
    return f"partly ({sum(checks)} of {len(checks)})"


def _increasing(values):
    values = np.asarray(values, dtype=float)
    return len(values) > 1 and bool(np.all(np.diff(values) > 0))


def _decreasing(values):
    return _increasing(-np.asarray(values, dtype=float))


def _slope(x, y):
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    return np.polyfit(x, y, 1)[0] if len(np.unique(x)) > 1 else np.nan


def _series(means, key, column, order=None):
    """{key value: (index labels, values)} of a mean table, e.g. per gradation over sn."""
    out = {}
    for label, part in means.groupby(key):
        part = part.set_index([c for c in means.columns if c not in (key, column)][0])
        if order is not None:
            part = part.reindex([o for o in order if o in part.index])
        out[label] = (list(part.index), part[column].values)
    return out


def _format(labels, values, unit, fmt="{:.0f}"):
    """'112 kPa at 50, 189 kPa at 100' style pairs (label, value)."""
    unit = f" {unit}" if unit else ""
    return ", ".join(
        f"{fmt.format(v)}{unit} at {x:g}"
        if isinstance(x, (int, float, np.floating))
        else f"{fmt.format(v)}{unit} for {x}"
        for x, v in zip(labels, values, strict=True)
    )


def findings(strength, fits, dilation, calibration, reference, gradation_order):
    """The findings table. ``gradation_order``: gradations from the finest to the coarsest."""
    rows = []

    def add(finding, checks, evidence, laboratory="", untested="not tested (no data)"):
        rows.append(
            {
                "finding": finding,
                "verdict": _verdict(checks, untested),
                "evidence": evidence,
                "laboratory": laboratory,
            }
        )

    mean = strength.groupby(["gradation", "normal_stress_kpa"], as_index=False).mean(
        numeric_only=True
    )
    by_grad = _series(mean[["gradation", "normal_stress_kpa", "peak_kpa"]], "gradation", "peak_kpa")
    add(
        "shear strength grows with normal stress",
        [_increasing(v) for _, v in by_grad.values()],
        "; ".join(f"{g}: {_format(x, v, 'kPa')} kPa" for g, (x, v) in by_grad.items()),
        "eq. 1 increases with normal stress for every gradation",
    )
    dem = fits[fits["source"] == "DEM"]
    lab = fits[fits["source"] != "DEM"]
    # two points fit any power law exactly (R^2 = 1): the claim needs three stresses
    stresses = _distinct_stresses(dem, strength)
    tested = dem[stresses >= MIN_STRESSES_FOR_POWER_LAW]
    add(
        "strength envelope is a power law tau = a sn^b (R^2 >= 0.95)",
        [r >= 0.95 for r in tested["r_squared"]],
        "; ".join(
            f"{r.gradation}: a={_with_se(r.a, getattr(r, 'a_se', np.nan), '{:.3g}')}, "
            f"b={_with_se(r.b, getattr(r, 'b_se', np.nan), '{:.3f}')}, R2={r.r_squared:.3f}"
            for r in dem.itertuples()
        ),
        "; ".join(
            f"{r.gradation}: a={r.a:.3g}, b={r.b:.3f}, R2={r.r_squared:.3f}"
            for r in lab.itertuples()
        ),
        untested=f"not tested (fewer than {MIN_STRESSES_FOR_POWER_LAW} normal stresses)",
    )
    sizes = [g for g in gradation_order if g in set(strength["gradation"])]
    by_sn = _series(
        mean[["normal_stress_kpa", "gradation", "peak_kpa"]], "normal_stress_kpa", "peak_kpa", sizes
    )
    add(
        "shear strength grows with particle size",
        [_increasing(v) for _, v in by_sn.values() if len(v) > 1],
        "; ".join(f"{sn:g} kPa: {_format(x, v, 'kPa')}" for sn, (x, v) in by_sn.items()),
        "eq. 1: "
        + "; ".join(
            f"{sn:g} kPa: " + ", ".join(f"{reference.peak_strength_kpa(g, sn):.0f}" for g in sizes)
            for sn in by_sn
        ),
        untested=ONE_GRADATION,
    )
    _friction_angle_findings(add, mean, sizes, reference)
    _dilation_findings(add, dilation, sizes, reference)
    if calibration is not None and len(calibration):
        _stiffness_findings(add, calibration)
    return pd.DataFrame(rows)


def _friction_angle_findings(add, mean, sizes, reference):
    angle = mean[["gradation", "normal_stress_kpa", "apparent_friction_angle_deg"]]
    by_grad = _series(angle, "gradation", "apparent_friction_angle_deg")
    stresses = sorted(mean["normal_stress_kpa"].unique())
    lab_angle = {
        g: apparent_friction_angle(reference.peak_strength_kpa(g, stresses), stresses)
        for g in sizes
    }
    slopes = {g: _slope(x, v) for g, (x, v) in by_grad.items()}
    add(
        "apparent friction angle falls with normal stress (fitted trend)",
        [slope < 0 for slope in slopes.values()],
        "; ".join(
            f"{g}: {_format(x, v, 'deg', '{:.1f}')} kPa, slope {slopes[g]:.3f} deg/kPa"
            for g, (x, v) in by_grad.items()
        ),
        "eq. 1: "
        + "; ".join(f"{g}: " + ", ".join(f"{a:.1f}" for a in v) for g, v in lab_angle.items()),
    )
    by_sn = _series(
        angle[["normal_stress_kpa", "gradation", "apparent_friction_angle_deg"]],
        "normal_stress_kpa",
        "apparent_friction_angle_deg",
        sizes,
    )
    lab_falls = [_decreasing([lab_angle[g][k] for g in sizes]) for k in range(len(stresses))]
    add(
        "apparent friction angle falls with particle size (the study's text)",
        [_decreasing(v) for _, v in by_sn.values() if len(v) > 1],
        "; ".join(f"{sn:g} kPa: {_format(x, v, 'deg', '{:.1f}')}" for sn, (x, v) in by_sn.items()),
        f"eq. 1 itself: falls with size at {sum(lab_falls)} of {len(lab_falls)} stresses "
        "(the study's text and its eq. 1 disagree)"
        if not all(lab_falls)
        else "eq. 1 agrees",
        untested=ONE_GRADATION,
    )


def _dilation_findings(add, dilation, sizes, reference):
    mean = dilation.groupby(["gradation", "normal_stress_kpa"], as_index=False).mean(
        numeric_only=True
    )
    then_dilates = [
        (r.max_compression_mm > 0.01) and (r.final_vertical_displacement_mm > -r.max_compression_mm)
        for r in dilation.itertuples()
    ]
    add(
        "compression first, then dilation",
        then_dilates,
        f"{sum(then_dilates)} of {len(then_dilates)} runs compress by more than 0.01 mm before "
        f"dilating; max compression {dilation['max_compression_mm'].min():.2f}-"
        f"{dilation['max_compression_mm'].max():.2f} mm",
        "every laboratory test compressed first (0.88-2.01 mm at 200 kPa)",
    )
    final = _series(
        mean[["gradation", "normal_stress_kpa", "final_vertical_displacement_mm"]],
        "gradation",
        "final_vertical_displacement_mm",
    )
    add(
        "less dilation at higher normal stress",
        [_decreasing(v) for _, v in final.values()],
        "final vertical displacement; "
        + "; ".join(f"{g}: {_format(x, v, 'mm', '{:.1f}')} kPa" for g, (x, v) in final.items()),
        "Fig. 6 of the study",
    )
    top = mean[mean["normal_stress_kpa"] == mean["normal_stress_kpa"].max()].set_index("gradation")
    top = top.reindex([g for g in sizes if g in top.index])
    # the laboratory at its highest tested stress per gradation (200 kPa for the study)
    lab = reference.dilation.sort_values("normal_stress_kpa").groupby("gradation").last()
    lab = lab.reindex(sizes)
    sn = mean["normal_stress_kpa"].max()
    add(
        f"compression grows with particle size (at {sn:g} kPa)",
        [_increasing(top["max_compression_mm"])] if len(top) > 1 else [],
        _format(list(top.index), top["max_compression_mm"], "mm", "{:.2f}"),
        _format(sizes, lab["max_compression_mm"], "mm", "{:.2f}")
        + f" at {lab['normal_stress_kpa'].iloc[0]:g} kPa ({reference.kind})",
        untested=ONE_GRADATION,
    )
    add(
        f"critical shear strain grows with particle size (at {sn:g} kPa)",
        [_increasing(top["critical_shear_strain"])] if len(top) > 1 else [],
        _format(list(top.index), 100 * top["critical_shear_strain"], "%", "{:.1f}"),
        _format(sizes, 100 * lab["critical_shear_strain"], "%", "{:.1f}"),
        untested=ONE_GRADATION,
    )


def _stiffness_findings(add, calibration):
    mean = calibration.groupby(["stiffness", "normal_stress_kpa"], as_index=False).mean(
        numeric_only=True
    )
    for column, sign, name, unit, fmt in (
        ("peak_kpa", 1, "stiffness raises the peak strength", "kPa", "{:.0f}"),
        ("initial_slope_kpa", 1, "stiffness raises the initial slope", "kPa", "{:.3g}"),
        ("strain_at_peak", -1, "stiffness lowers the strain at peak", "", "{:.3f}"),
    ):
        series = _series(
            mean[["normal_stress_kpa", "stiffness", column]], "normal_stress_kpa", column
        )
        slopes = {sn: _slope(np.log10(k), v) for sn, (k, v) in series.items()}
        add(
            f"{name} (fitted trend)",
            [sign * slope > 0 for slope in slopes.values()],
            "; ".join(
                f"{sn:g} kPa: " + ", ".join(fmt.format(v) for v in vals) + f" {unit}".rstrip()
                for sn, (_, vals) in series.items()
            )
            + " for k = "
            + ", ".join(f"{k:.0e}" for k in sorted(calibration["stiffness"].unique()))
            + " N/m; slope per decade of k: "
            + ", ".join(f"{slopes[sn]:.3g}" for sn in series),
            "Fig. 11 of the study",
        )
