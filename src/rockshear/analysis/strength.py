"""What the engineer reads: strengths, envelopes, friction angles, dilation, calibration.

Functions take the aggregated datasets (dims such as gradation or stiffness, normal_stress
in kPa, replicate, shear_strain; stresses in Pa, displacements in m) and return xarray
objects or tidy pandas frames in the field's units (kPa, mm, degrees). No file IO here.

Smoothing: the DEM and laboratory curves fluctuate, so peaks, the maximum compression and
the critical strain are read from a centred moving average of ``smoothing_records`` points
of the strain grid (a box filter; 5 points of 0.1 % strain by default).
"""

import warnings

import numpy as np
import pandas as pd
import xarray as xr
from scipy import stats
from scipy.optimize import OptimizeWarning, curve_fit

# --- curves ------------------------------------------------------------------------------------


def smoothed(curve, records, dim="shear_strain"):
    """Centred moving average along ``dim`` (points beyond a run's end stay NaN)."""
    mean = curve.rolling({dim: records}, center=True, min_periods=1).mean()
    return mean.where(curve.notnull())


def _at_extreme(curve, which, strain=None, dim="shear_strain"):
    """Value and strain at the max (or min) along ``dim``; NaN for an empty run.

    ``strain`` defaults to the ``dim`` coordinate (the strain grid of a dataset).
    """
    strain = curve[dim] if strain is None else strain
    empty = curve.isnull().all(dim)
    filled = curve.fillna(-np.inf if which == "max" else np.inf)
    index = filled.argmax(dim) if which == "max" else filled.argmin(dim)
    value = curve.isel({dim: index}).where(~empty)
    at = strain.isel({dim: index}).where(~empty)
    return value.drop_vars(dim, errors="ignore"), at.drop_vars(dim, errors="ignore")


def _at_end(curve):
    """The value at the last strain each run reached (runs may end early: NaN after)."""
    last = curve.notnull().cumsum("shear_strain").argmax("shear_strain")
    return curve.isel(shear_strain=last).drop_vars("shear_strain")


def peak_strength(ds, smoothing_records, dim="shear_strain"):
    """Peak shear strength (Pa) and the strain at it, from the smoothed shear stress.

    The one definition of the peak: ``dim`` is ``shear_strain`` on a dataset's strain grid,
    or ``record`` in a run file (whose ``shear_strain`` variable runs along the records);
    ``smoothing_records=1`` gives the largest recorded value.
    """
    curve = smoothed(ds["shear_stress"], smoothing_records, dim)
    peak, strain = _at_extreme(curve, "max", ds["shear_strain"], dim)
    return xr.Dataset(
        {
            "peak_shear_strength": peak.assign_attrs(
                units="Pa", long_name=f"peak of the {smoothing_records}-point moving average"
            ),
            "strain_at_peak": strain.assign_attrs(units="1", long_name="shear strain at the peak"),
        }
    )


def residual_strength(ds, window):
    """Mean shear stress (Pa) over the last ``window`` of strain each run reached."""
    tau = ds["shear_stress"]
    strain = tau["shear_strain"]
    end = strain.where(tau.notnull()).max("shear_strain")
    residual = tau.where(strain >= end - window).mean("shear_strain")
    return residual.assign_attrs(
        units="Pa", long_name=f"mean shear stress over the last {window:g} of shear strain"
    )


def initial_slope(ds, strain_limit):
    """Least-squares slope (Pa per unit strain) through the origin up to ``strain_limit``."""
    part = ds["shear_stress"].sel(shear_strain=slice(0.0, strain_limit))
    strain = part["shear_strain"]
    slope = (part * strain).sum("shear_strain") / (strain**2).sum()
    return slope.assign_attrs(units="Pa", long_name=f"initial slope up to {strain_limit:g} strain")


def dilation(ds, smoothing_records, box_width):
    """Maximum compression, critical shear strain and peak dilation angle per run.

    The critical shear strain separates compression from dilation: the strain at the lowest
    point of the smoothed vertical displacement (0 when the specimen never compresses). The
    dilation angle is atan(d vertical / d shear displacement), shear displacement being
    strain x ``box_width`` (the box dimension along the shear direction, eq. 4).
    """
    dz = smoothed(ds["vertical_displacement"], smoothing_records)
    lowest, strain_at_lowest = _at_extreme(dz, "min")
    compressed = lowest < 0.0
    max_compression = xr.where(compressed, -lowest, 0.0).where(lowest.notnull())
    critical = xr.where(compressed, strain_at_lowest, 0.0).where(lowest.notnull())
    slope = dz.differentiate("shear_strain") / box_width
    angle = np.degrees(np.arctan(slope.max("shear_strain")))
    final = _at_end(ds["vertical_displacement"])
    return xr.Dataset(
        {
            "max_compression": max_compression.assign_attrs(
                units="m", long_name="largest compression (positive) of the smoothed curve"
            ),
            "critical_shear_strain": critical.assign_attrs(
                units="1", long_name="shear strain where compression turns to dilation"
            ),
            "peak_dilation_angle": angle.assign_attrs(
                units="degree", long_name="largest atan(d vertical / d shear displacement)"
            ),
            "final_vertical_displacement": final.assign_attrs(
                units="m", long_name="vertical displacement at the end of shearing"
            ),
        }
    )


# --- envelopes and friction angles -------------------------------------------------------------


def power_law(normal_stress, a, b):
    return a * normal_stress**b


def fit_power_law(normal_stress_kpa, strength_kpa):
    """tau_f = a sigma_n^b by nonlinear least squares in stress units (kPa), with R^2.

    ``a_se``, ``b_se``: standard errors, the square roots of the diagonal of the parameter
    covariance (residual variance over n - 2 degrees of freedom); NaN for fewer than 3
    points, where the fit is exact and says nothing of its uncertainty. ``normal_stresses``:
    how many distinct stresses the fit went through.
    """
    sn = np.asarray(normal_stress_kpa, dtype=float)
    tau = np.asarray(strength_kpa, dtype=float)
    keep = np.isfinite(sn) & np.isfinite(tau) & (tau > 0)
    sn, tau = sn[keep], tau[keep]
    stresses = int(len(np.unique(sn)))
    if stresses < 2:
        return {
            "a": np.nan,
            "b": np.nan,
            "a_se": np.nan,
            "b_se": np.nan,
            "r_squared": np.nan,
            "points": int(len(sn)),
            "normal_stresses": stresses,
        }
    # a straight line in log-log space is the starting guess
    b0, log_a0 = np.polyfit(np.log(sn), np.log(tau), 1)
    with warnings.catch_warnings():  # an exact fit (two points) has no covariance
        warnings.simplefilter("ignore", OptimizeWarning)
        (a, b), covariance = curve_fit(power_law, sn, tau, p0=(np.exp(log_a0), b0), maxfev=10000)
    a_se, b_se = np.sqrt(np.diag(covariance)) if len(sn) > 2 else (np.nan, np.nan)
    residual = tau - power_law(sn, a, b)
    total = np.sum((tau - tau.mean()) ** 2)
    r_squared = 1.0 - np.sum(residual**2) / total if total > 0 else np.nan
    return {
        "a": float(a),
        "b": float(b),
        "a_se": float(a_se),
        "b_se": float(b_se),
        "r_squared": float(r_squared),
        "points": int(len(sn)),
        "normal_stresses": stresses,
    }


BOOTSTRAP_COLUMNS = ("a_low", "a_high", "b_low", "b_high")


def bootstrap_parameters(normal_stress_kpa, strength_kpa, samples=1000, seed=0, level=0.95):
    """Percentile bootstrap intervals of a and b, resampling the replicates at each stress.

    scipy.stats.bootstrap resamples each stress's replicates independently (a stratified
    bootstrap, so every resample keeps every stress); stresses with a single run stay fixed.
    NaN when no stress has two replicates or fewer than two stresses exist.
    """
    frame = pd.DataFrame({"sn": normal_stress_kpa, "tau": strength_kpa}).dropna()
    groups = {sn: part["tau"].to_numpy() for sn, part in frame.groupby("sn")}
    varied = [sn for sn, g in groups.items() if len(g) > 1]
    if not varied or len(groups) < 2:
        return dict.fromkeys(BOOTSTRAP_COLUMNS, np.nan)
    fixed = [sn for sn in groups if sn not in varied]
    fixed_sn = np.array(fixed, dtype=float)
    fixed_tau = np.array([groups[sn][0] for sn in fixed], dtype=float)

    def parameters(*resampled):
        sn = np.concatenate(
            [fixed_sn, *(np.full(len(g), s) for g, s in zip(resampled, varied, strict=True))]
        )
        tau = np.concatenate([fixed_tau, *resampled])
        fit = fit_power_law(sn, tau)
        return np.array([fit["a"], fit["b"]])

    result = stats.bootstrap(
        [groups[sn] for sn in varied],
        parameters,
        vectorized=False,
        n_resamples=samples,
        confidence_level=level,
        method="percentile",
        rng=np.random.default_rng(seed),
    )
    low, high = result.confidence_interval
    return {"a_low": low[0], "a_high": high[0], "b_low": low[1], "b_high": high[1]}


def _run_table(columns):
    """Per-run values as a tidy frame, one row per run that exists (NaN runs dropped)."""
    frame = xr.Dataset(columns).to_dataframe().reset_index()
    frame = frame.rename(columns={"normal_stress": "normal_stress_kpa"})
    return frame.dropna(subset=[next(iter(columns))])


def strength_table(ds, smoothing_records, residual_window):
    """One row per run: peak, strain at peak, residual, apparent friction angle (kPa, deg)."""
    peaks = peak_strength(ds, smoothing_records)
    frame = _run_table(
        {
            "peak_kpa": peaks["peak_shear_strength"] / 1e3,
            "strain_at_peak": peaks["strain_at_peak"],
            "residual_kpa": residual_strength(ds, residual_window) / 1e3,
        }
    )
    frame["apparent_friction_angle_deg"] = apparent_friction_angle(
        frame["peak_kpa"], frame["normal_stress_kpa"]
    )
    return frame


def apparent_friction_angle(strength_kpa, normal_stress_kpa):
    """atan(tau_f / sigma_n), degrees."""
    return np.degrees(np.arctan(np.asarray(strength_kpa) / np.asarray(normal_stress_kpa)))


def envelope_fits(strength, reference, bootstrap_samples=1000, seed=0, level=0.95):
    """DEM fits per gradation next to the laboratory's (eq. 1 or the user's curves).

    DEM rows carry standard errors (``a_se``, ``b_se``) and, where replicates exist,
    bootstrap intervals at ``level`` (``a_low``... see bootstrap_parameters).
    """
    rows = []
    for gradation, runs in strength.groupby("gradation"):
        fit = fit_power_law(runs["normal_stress_kpa"], runs["peak_kpa"])
        interval = bootstrap_parameters(
            runs["normal_stress_kpa"], runs["peak_kpa"], bootstrap_samples, seed, level
        )
        rows.append({"gradation": gradation, "source": "DEM", **fit, **interval})
    for _, lab in reference.envelopes.iterrows():
        rows.append(
            {
                "gradation": lab["gradation"],
                "source": f"laboratory ({lab['kind']})",
                "a": lab["a"],
                "b": lab["b"],
                "r_squared": lab["r_squared"],
                "points": lab.get("points", np.nan),
            }
        )
    return pd.DataFrame(rows)


def bootstrap_envelope(strength, samples=1000, seed=0, level=0.95, points=50):
    """Confidence band of the DEM envelope, resampling replicates at each normal stress.

    Returns rows (gradation, normal_stress_kpa, median, lower, upper) on a stress grid, and
    empty when no gradation has two replicates at some stress (nothing to resample).
    """
    rng = np.random.default_rng(seed)
    rows = []
    for gradation, runs in strength.groupby("gradation"):
        groups = [g["peak_kpa"].values for _, g in runs.groupby("normal_stress_kpa")]
        stresses = sorted(runs["normal_stress_kpa"].unique())
        if max(len(g) for g in groups) < 2 or len(stresses) < 2:
            continue
        grid = np.linspace(min(stresses), max(stresses), points)
        curves = np.empty((samples, points))
        for k in range(samples):
            tau = np.concatenate([rng.choice(g, size=len(g)) for g in groups])
            sn = np.concatenate([np.full(len(g), s) for g, s in zip(groups, stresses, strict=True)])
            fit = fit_power_law(sn, tau)
            curves[k] = power_law(grid, fit["a"], fit["b"])
        tail = 100 * (1 - level) / 2
        low, mid, high = np.nanpercentile(curves, [tail, 50, 100 - tail], axis=0)
        for s, m, lo, hi in zip(grid, mid, low, high, strict=True):
            rows.append(
                {
                    "gradation": gradation,
                    "normal_stress_kpa": s,
                    "median_kpa": m,
                    "lower_kpa": lo,
                    "upper_kpa": hi,
                }
            )
    return pd.DataFrame(
        rows, columns=["gradation", "normal_stress_kpa", "median_kpa", "lower_kpa", "upper_kpa"]
    )


def friction_angle_trend(strength, fits):
    """Per gradation: the linear trend of the apparent angle with sigma_n, and the angle the
    power-law envelope implies, atan(a sigma_n^(b-1)), at the lowest and highest stress."""
    rows = []
    dem = fits[fits["source"] == "DEM"].set_index("gradation")
    for gradation, runs in strength.groupby("gradation"):
        sn, phi = runs["normal_stress_kpa"].values, runs["apparent_friction_angle_deg"].values
        slope, intercept = np.polyfit(sn, phi, 1) if len(np.unique(sn)) > 1 else (np.nan,) * 2
        a, b = dem.loc[gradation, ["a", "b"]]
        rows.append(
            {
                "gradation": gradation,
                "slope_deg_per_kpa": slope,
                "intercept_deg": intercept,
                "envelope_angle_low_deg": float(np.degrees(np.arctan(a * sn.min() ** (b - 1)))),
                "envelope_angle_high_deg": float(np.degrees(np.arctan(a * sn.max() ** (b - 1)))),
                "normal_stress_low_kpa": sn.min(),
                "normal_stress_high_kpa": sn.max(),
            }
        )
    return pd.DataFrame(rows)


def dilation_table(ds, smoothing_records, box_width):
    table = dilation(ds, smoothing_records, box_width).to_dataframe().reset_index()
    table = table.rename(columns={"normal_stress": "normal_stress_kpa"})
    table = table.dropna(subset=["max_compression"])
    table["max_compression_mm"] = table.pop("max_compression") * 1e3
    table["final_vertical_displacement_mm"] = table.pop("final_vertical_displacement") * 1e3
    table = table.rename(columns={"peak_dilation_angle": "peak_dilation_angle_deg"})
    return table


# --- calibration -------------------------------------------------------------------------------


def calibration_table(ds, smoothing_records, slope_strain):
    """Per stiffness and run: peak (kPa), strain at peak, initial slope (kPa per unit strain)."""
    peaks = peak_strength(ds, smoothing_records)
    return _run_table(
        {
            "peak_kpa": peaks["peak_shear_strength"] / 1e3,
            "strain_at_peak": peaks["strain_at_peak"],
            "initial_slope_kpa": initial_slope(ds, slope_strain) / 1e3,
        }
    )


def calibration_error(ds, reference, gradation, smoothing_records):
    """Error of each swept stiffness against the laboratory.

    peak_rms_relative_error: RMS over runs of (DEM peak - lab peak) / lab peak, the lab peak
    from eq. 1 or the user's envelope; curve_rmse_kpa: RMS difference of the shear stress
    curves over the strain both reach (only when laboratory curves are given).
    """
    known = sorted(reference.envelopes["gradation"])
    if gradation not in known:
        raise ValueError(
            f"calibration.gradation: {gradation!r} has no laboratory reference; "
            f"allowed: {known} (or give laboratory curves for it: analysis.lab_curves)"
        )
    peaks = peak_strength(ds, smoothing_records)["peak_shear_strength"] / 1e3
    lab = xr.DataArray(
        reference.peak_strength_kpa(gradation, ds["normal_stress"].values),
        coords={"normal_stress": ds["normal_stress"].values},
    )
    relative = (peaks - lab) / lab
    rms = np.sqrt((relative**2).mean(["normal_stress", "replicate"]))
    table = pd.DataFrame(
        {"stiffness": ds["stiffness"].values, "peak_rms_relative_error": rms.values}
    )
    table["curve_rmse_kpa"] = _curve_rmse(ds, reference, gradation)
    return table


def _curve_rmse(ds, reference, gradation):
    """Per stiffness: RMS over stresses of the RMS curve difference (kPa) on the lab's strains."""
    curves = reference.curves
    if curves is None or gradation not in curves["gradation"].values:
        return np.nan
    lab = curves["shear_stress"].sel(gradation=gradation).mean("replicate")
    errors = []
    for k in ds["stiffness"].values:
        dem = ds["shear_stress"].sel(stiffness=k).mean("replicate")
        squares = []
        for sn in np.intersect1d(ds["normal_stress"].values, lab["normal_stress"].values):
            measured = lab.sel(normal_stress=sn).dropna("shear_strain")
            model = dem.sel(normal_stress=sn).dropna("shear_strain")
            x, y = measured["shear_strain"].values, measured.values
            inside = x <= model["shear_strain"].values.max()  # the strain both reach
            difference = (
                np.interp(x[inside], model["shear_strain"].values, model.values) - y[inside]
            )
            squares.append(np.mean(difference**2))
        errors.append(np.sqrt(np.mean(squares)) / 1e3 if squares else np.nan)
    return errors


def select_stiffness(errors, refine=False):
    """The swept stiffness with the smallest peak error; with ``refine``, the vertex of a
    parabola in log10(k) through the best point and its neighbours, kept between the two
    best sweep points (no new simulations: an interpolated estimate, labelled as such)."""
    table = errors.sort_values("stiffness").reset_index(drop=True)
    error = table["peak_rms_relative_error"].values
    best = int(np.nanargmin(error))
    choice = {
        "stiffness": float(table["stiffness"][best]),
        "method": "best sweep point",
        "criterion": "RMS of the relative peak-strength error against the laboratory",
        "error": float(error[best]),
        "sweep": {float(k): float(e) for k, e in zip(table["stiffness"], error, strict=True)},
    }
    if refine and 0 < best < len(table) - 1:
        x = np.log10(table["stiffness"].values[best - 1 : best + 2])
        c2, c1, _ = np.polyfit(x, error[best - 1 : best + 2], 2)
        neighbour = best - 1 if error[best - 1] < error[best + 1] else best + 1
        lo, hi = sorted((x[1], x[1 + (neighbour - best)]))
        if c2 > 0:
            vertex = float(np.clip(-c1 / (2 * c2), lo, hi))
            choice["stiffness"] = float(f"{10**vertex:.3g}")
            choice["method"] = "parabola in log10(k) through the best point and its neighbours"
    elif refine:
        choice["method"] = "best sweep point (at the end of the sweep: no refinement possible)"
    return choice
