"""The study's curve figures (3, 4, 5, 6, 10, 11, 12) from the aggregated datasets.

Colours from cividis (its lightness rises monotonically), line styles and markers tell the
series apart, so the figures survive grayscale print. Plain dashes are kept for the runs
that failed a quality gate (the dataset's per-run ``quality`` starts with "failed"): such a
curve is drawn dashed, its legend entry says "failed" and the figure carries the note
"dashed: failed a quality gate". A dataset whose failed runs were left out
(``analysis.aggregate.passed_runs``, config ``analysis.exclude_failed``) is drawn as the mean
of the runs that passed, solid, with the count left out in the legend and the note. Each
function returns a Figure; the rule scripts write the files.
"""

import textwrap

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure

from ..analysis.strength import apparent_friction_angle, power_law, smoothed

# no plain dashes among the series' styles: they mark the failed runs
STYLES = ["-", "-.", ":", (0, (5, 1, 1, 1, 1, 1)), (0, (1, 1))]
FAILED_STYLE = "--"
FAILED_NOTE = "dashed: failed a quality gate"
LEFT_OUT_NOTE = "means of the runs that passed every quality gate"
MARKERS = ["o", "s", "^", "D", "v", "P"]


def colour(k, n):
    """Series k of n: cividis from dark blue to a yellow-grey light enough to tell apart and
    dark enough to print (its grey level rises with k)."""
    return mpl.colormaps["cividis"](0.8 * k / max(n - 1, 1))


def _suptitle(fig, text, fontsize="medium"):
    """An overall title wrapped to the figure's width (a one-panel figure is narrow)."""
    fig.suptitle(textwrap.fill(text, max(30, int(11 * fig.get_figwidth()))), fontsize=fontsize)


def _panels(n, width=4.0, height=3.2, rows=1, sharey=True):
    cols = int(np.ceil(n / rows))
    fig = Figure(figsize=(width * cols, height * rows), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols, sharey=sharey, squeeze=False).ravel())
    for ax in axes[n:]:
        ax.set_visible(False)
    return fig, axes[:n]


def failed_runs(ds, **where):
    """(failed, runs): how many of the runs behind one curve failed a quality gate (their
    ``quality`` starts with "failed"), and how many runs there are; (0, 0) without quality."""
    if "quality" not in ds:
        return 0, 0
    values = [str(v) for v in np.atleast_1d(ds["quality"].sel(**where).values).ravel()]
    runs = [v for v in values if v]  # "": no such run
    return sum(v.startswith("failed") for v in runs), len(runs)


def left_out(ds):
    """Whether ``ds``'s failed runs were left out (``passed_runs`` records how many)."""
    return "excluded_runs" in ds.attrs


def _style(k, failed, excluded=False):
    """Series k's line style, or plain dashes when a run behind it failed (and is drawn)."""
    return FAILED_STYLE if failed and not excluded else STYLES[k % len(STYLES)]


def _failed_label(label, failed, runs, excluded=False):
    if not failed:
        return label
    if excluded:
        return f"{label}, {failed} of {runs} left out"
    return f"{label}, failed" if failed == runs else f"{label}, {failed} of {runs} failed"


def _note_failed(fig, failed, runs, excluded=False):
    """The figure-wide note under the panels when any run failed a quality gate."""
    if failed and excluded:
        note = f"{LEFT_OUT_NOTE} ({failed} of {runs} runs failed one and are left out)"
        fig.supxlabel(note, fontsize=7, color="0.2")
    elif failed:
        fig.supxlabel(f"{FAILED_NOTE} ({failed} of {runs} runs)", fontsize=7, color="0.2")


def _run_points(ax, runs, x, y, marker, shade, label):
    """A gradation's runs as markers: filled, or open for the runs that failed a quality gate
    (the strength table's ``quality`` column starts with "failed")."""
    failed = runs["quality"].astype(str).str.startswith("failed") if "quality" in runs else None
    if failed is None or not failed.any():
        ax.plot(runs[x], runs[y], marker, color=shade, label=label)
        return
    ax.plot(runs.loc[~failed, x], runs.loc[~failed, y], marker, color=shade, label=label)
    ax.plot(
        runs.loc[failed, x],
        runs.loc[failed, y],
        marker,
        color=shade,
        markerfacecolor="none",
        label=f"{label}: open, failed a quality gate",
    )


def _mean_curve(ds, name, **where):
    curve = ds[name].sel(**where)
    return curve.mean("replicate") if "replicate" in curve.dims else curve


def _curves_by_stress(ds, name, scale, ylabel, smoothing=1):
    gradations = [str(g) for g in ds["gradation"].values]
    fig, axes = _panels(len(gradations))
    stresses = ds["normal_stress"].values
    all_failed = all_runs = 0
    excluded = left_out(ds)
    for ax, g in zip(axes, gradations, strict=True):
        panel_failed = 0
        for k, sn in enumerate(stresses):
            curve = smoothed(_mean_curve(ds, name, gradation=g, normal_stress=sn), smoothing)
            failed, runs = failed_runs(ds, gradation=g, normal_stress=sn)
            ax.plot(
                100 * curve["shear_strain"],
                curve * scale,
                color=colour(k, len(stresses)),
                linestyle=_style(k, failed, excluded),
                label=_failed_label(f"{sn:g} kPa", failed, runs, excluded),
            )
            panel_failed += failed
            all_failed, all_runs = all_failed + failed, all_runs + runs
        ax.set_title(f"gradation {g}")
        ax.set_xlabel("shear strain (%)")
        ax.grid(alpha=0.3)
        if panel_failed:  # its own legend: which of its curves failed
            ax.legend(title="normal stress", fontsize="small")
    axes[0].set_ylabel(ylabel)
    axes[-1].legend(title="normal stress", fontsize="small")
    _note_failed(fig, all_failed, all_runs, excluded)
    return fig, axes


def fig03_stress_strain(campaign):
    """Shear stress against shear strain, each gradation at each normal stress."""
    fig, _ = _curves_by_stress(campaign, "shear_stress", 1e-3, "shear stress (kPa)")
    return fig


def fig06_vertical_displacement(campaign, reference):
    """Vertical displacement against shear strain; the laboratory's quoted 200 kPa point."""
    fig, axes = _curves_by_stress(
        campaign, "vertical_displacement", 1e3, "vertical displacement (mm)"
    )
    lab = reference.dilation
    curves = reference.curves
    for ax, g in zip(axes, campaign["gradation"].values, strict=True):
        ax.axhline(0.0, color="0.5", linewidth=0.6)
        if curves is not None and str(g) in curves["gradation"].values:
            for k, sn in enumerate(curves["normal_stress"].values):
                curve = _mean_curve(curves, "vertical_displacement", gradation=g, normal_stress=sn)
                label = "laboratory curves" if k == 0 else None
                ax.plot(100 * curve["shear_strain"], 1e3 * curve, "k:", linewidth=0.8, label=label)
        points = lab[lab["gradation"] == str(g)]
        # a laboratory point belongs next to curves at its own stress only
        points = points[np.isin(points["normal_stress_kpa"], campaign["normal_stress"].values)]
        if len(points):
            stresses = ", ".join(f"{sn:g}" for sn in points["normal_stress_kpa"])
            ax.plot(
                100 * points["critical_shear_strain"],
                -points["max_compression_mm"],
                "kx",
                markersize=8,
                label=f"laboratory, {stresses} kPa",
            )
        ax.legend(fontsize="x-small")
    shown = lab[np.isin(lab["normal_stress_kpa"], campaign["normal_stress"].values)]
    quoted = ", ".join(f"{sn:g}" for sn in sorted(lab["normal_stress_kpa"].unique()))
    _suptitle(
        fig,
        f"x: laboratory maximum compression at the critical strain ({reference.kind})"
        if len(shown)
        else f"laboratory maximum compression quoted at {quoted} kPa only: "
        "none of these runs' stresses, so not shown",
    )
    return fig


def fig10_normal_stress(campaign):
    """The servo-controlled normal stress during shearing, against its target."""
    fig, axes = _curves_by_stress(campaign, "measured_normal_stress", 1e-3, "normal stress (kPa)")
    for ax in axes:
        for k, sn in enumerate(campaign["normal_stress"].values):
            ax.axhline(sn, color=colour(k, campaign.sizes["normal_stress"]), linewidth=0.5)
    return fig


def _plus_minus(fit, name, fmt):
    """'5.21 +/- 0.31 [4.8, 5.8]': value, standard error, bootstrap interval (when known)."""
    text = fmt.format(fit[name])
    se = fit.get(f"{name}_se", np.nan)
    if np.isfinite(se):
        text += f" \u00b1 {fmt.format(se)}"
    low, high = fit.get(f"{name}_low", np.nan), fit.get(f"{name}_high", np.nan)
    if np.isfinite(low) and np.isfinite(high):
        text += f" [{fmt.format(low)}, {fmt.format(high)}]"
    return text


def _fit_label(gradation, fit):
    """The DEM envelope with its uncertainty: a, b +/- standard error [bootstrap interval]."""
    return (
        f"fit {gradation}: a = {_plus_minus(fit, 'a', '{:.3g}')}, "
        f"b = {_plus_minus(fit, 'b', '{:.3f}')}"
    )


def fig04_envelopes(strength, fits, bands, reference):
    """Peak strength against normal stress: DEM points and fits, laboratory envelopes."""
    fig = Figure(figsize=(7.5, 4.2), layout="constrained")
    ax = fig.subplots()
    gradations = sorted(strength["gradation"].unique())
    grid = np.linspace(
        0.8 * strength["normal_stress_kpa"].min(), strength["normal_stress_kpa"].max() * 1.05
    )
    dem = fits[fits["source"] == "DEM"].set_index("gradation")
    lab = reference.envelopes.set_index("gradation")
    for k, g in enumerate(gradations):
        shade = colour(k, len(gradations))
        runs = strength[strength["gradation"] == g]
        if not bands.empty and g in set(bands["gradation"]):
            band = bands[bands["gradation"] == g]
            ax.fill_between(
                band["normal_stress_kpa"],
                band["lower_kpa"],
                band["upper_kpa"],
                color=shade,
                alpha=0.2,
            )
        _run_points(ax, runs, "normal_stress_kpa", "peak_kpa", MARKERS[k], shade, f"DEM {g}")
        a, b = dem.loc[g, ["a", "b"]]
        ax.plot(grid, power_law(grid, a, b), "-", color=shade, label=_fit_label(g, dem.loc[g]))
        if g in lab.index:
            la, lb = lab.loc[g, ["a", "b"]]
            ax.plot(
                grid,
                power_law(grid, la, lb),
                "--",
                color=shade,
                label=f"laboratory {g}: {la:.3g} sn^{lb:.3f}",
            )
    ax.set_xlabel("normal stress (kPa)")
    ax.set_ylabel("peak shear strength (kPa)")
    ax.set_title(f"strength envelopes (laboratory: {reference.kind})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="x-small", loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return fig


def fig05_friction_angles(strength, fits, reference):
    """Apparent friction angle atan(tau_f / sigma_n) with the trend the envelopes imply."""
    fig = Figure(figsize=(5.5, 4.2), layout="constrained")
    ax = fig.subplots()
    gradations = sorted(strength["gradation"].unique())
    grid = np.linspace(strength["normal_stress_kpa"].min(), strength["normal_stress_kpa"].max())
    dem = fits[fits["source"] == "DEM"].set_index("gradation")
    lab = reference.envelopes.set_index("gradation")
    for k, g in enumerate(gradations):
        shade = colour(k, len(gradations))
        runs = strength[strength["gradation"] == g]
        _run_points(
            ax,
            runs,
            "normal_stress_kpa",
            "apparent_friction_angle_deg",
            MARKERS[k],
            shade,
            f"DEM {g}",
        )
        a, b = dem.loc[g, ["a", "b"]]
        ax.plot(grid, apparent_friction_angle(power_law(grid, a, b), grid), "-", color=shade)
        if g in lab.index:
            la, lb = lab.loc[g, ["a", "b"]]
            ax.plot(
                grid,
                apparent_friction_angle(power_law(grid, la, lb), grid),
                "--",
                color=shade,
                label=f"laboratory {g} (eq. 1)"
                if reference.kind == "fitted"
                else f"laboratory {g}",
            )
    ax.set_xlabel("normal stress (kPa)")
    ax.set_ylabel("apparent friction angle (degree)")
    ax.set_title("solid: DEM envelope trend, dashed: laboratory")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="x-small")
    return fig


def _lab_line(ax, reference, gradation, normal_stress, strains):
    """The laboratory at one stress: its curve if the user gave one, else the eq. 1 peak."""
    curves = reference.curves
    if curves is not None and gradation in curves["gradation"].values:
        if normal_stress in curves["normal_stress"].values:
            curve = _mean_curve(
                curves, "shear_stress", gradation=gradation, normal_stress=normal_stress
            )
            ax.plot(100 * curve["shear_strain"], curve / 1e3, "k--", label="laboratory curve")
            return
    if gradation in set(reference.envelopes["gradation"]):
        peak = reference.peak_strength_kpa(gradation, normal_stress)
        ax.axhline(peak, color="k", linestyle="--", linewidth=1.0, label="laboratory peak (eq. 1)")


def fig11_stiffness_sweep(calibration, reference, gradation):
    """Shear stress-strain curves for each swept stiffness, against the laboratory."""
    stresses = calibration["normal_stress"].values
    fig, axes = _panels(len(stresses), sharey=False, rows=1 if len(stresses) < 4 else 2)
    stiffness = calibration["stiffness"].values
    all_failed = all_runs = 0
    excluded = left_out(calibration)
    for ax, sn in zip(axes, stresses, strict=True):
        for k, kn in enumerate(stiffness):
            curve = _mean_curve(calibration, "shear_stress", stiffness=kn, normal_stress=sn)
            failed, runs = failed_runs(calibration, stiffness=kn, normal_stress=sn)
            all_failed, all_runs = all_failed + failed, all_runs + runs
            ax.plot(
                100 * curve["shear_strain"],
                curve / 1e3,
                color=colour(k, len(stiffness)),
                linestyle=_style(k, failed, excluded),
                label=_failed_label(f"k = {kn:.0e} N/m", failed, runs, excluded),
            )
        _lab_line(ax, reference, gradation, sn, calibration["shear_strain"])
        ax.set_title(f"gradation {gradation}, {sn:g} kPa")
        ax.set_xlabel("shear strain (%)")
        ax.set_ylabel("shear stress (kPa)")
        ax.grid(alpha=0.3)
    axes[-1].legend(fontsize="x-small")
    _note_failed(fig, all_failed, all_runs, excluded)
    return fig


def fig12_dem_vs_lab(campaign, reference):
    """DEM against the laboratory at each normal stress, one row per gradation."""
    gradations = [str(g) for g in campaign["gradation"].values]
    stresses = campaign["normal_stress"].values
    fig, axes = _panels(
        len(gradations) * len(stresses), width=3.2, height=2.6, rows=len(gradations), sharey=False
    )
    axes = axes.reshape(len(gradations), len(stresses))
    for i, g in enumerate(gradations):
        for j, sn in enumerate(stresses):
            ax = axes[i, j]
            curve = _mean_curve(campaign, "shear_stress", gradation=g, normal_stress=sn)
            ax.plot(100 * curve["shear_strain"], curve / 1e3, "0.3", label="DEM")
            _lab_line(ax, reference, g, sn, campaign["shear_strain"])
            failed, runs = failed_runs(campaign, gradation=g, normal_stress=sn)
            # the laboratory is dashed here: a failed run is named in the panel's title
            title = f"{g}, {sn:g} kPa"
            ax.set_title(_failed_label(title, failed, runs, left_out(campaign)), fontsize="medium")
            ax.set_xlabel("shear strain (%)")
            ax.set_ylabel("shear stress (kPa)")
            ax.grid(alpha=0.3)
    axes[0, -1].legend(fontsize="x-small")
    _suptitle(
        fig,
        "DEM against the laboratory: shear stress against shear strain "
        f"(laboratory: {reference.kind})",
        fontsize="large",
    )
    return fig
