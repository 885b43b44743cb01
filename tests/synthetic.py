"""Synthetic datasets with known answers for the analysis and figure tests (no tests here)."""

from pathlib import Path

import numpy as np
import xarray as xr

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "resources/lab/study_2014.yaml"
STRAIN = np.round(np.arange(0.0, 0.1500001, 0.001), 6)
BOX_WIDTH = 0.30


def one(value):
    """The single value of a one-run result."""
    return float(np.asarray(value).squeeze())


def campaign(tau, dz=None, gradations=("A",), stresses=(50.0,), replicates=(1,)):
    """A dataset on the campaign layout from curve functions tau(g, sn, r, strain) in Pa."""
    shape = (len(gradations), len(stresses), len(replicates), len(STRAIN))
    t, z = np.empty(shape), np.empty(shape)
    for i, g in enumerate(gradations):
        for j, sn in enumerate(stresses):
            for k, r in enumerate(replicates):
                t[i, j, k] = tau(g, sn, r, STRAIN)
                z[i, j, k] = dz(g, sn, r, STRAIN) if dz else 0.0
    dims = ("gradation", "normal_stress", "replicate", "shear_strain")
    return xr.Dataset(
        {"shear_stress": (dims, t), "vertical_displacement": (dims, z)},
        coords={
            "gradation": list(gradations),
            "normal_stress": list(stresses),
            "replicate": list(replicates),
            "shear_strain": STRAIN,
        },
    )


def softening_curve(peak, strain_at_peak, residual):
    """Rises as a sine to the peak, then decays linearly to the residual at 15 %."""

    def tau(g, sn, r, x):
        rise = peak * np.sin(0.5 * np.pi * np.minimum(x / strain_at_peak, 1.0))
        fall = peak + (residual - peak) * (x - strain_at_peak) / (0.15 - strain_at_peak)
        return np.where(x <= strain_at_peak, rise, fall)

    return tau


def compression_then_dilation(depth, critical, slope):
    """A parabola down to -depth at the critical strain, then a straight rise."""

    def dz(g, sn, r, x):
        down = -depth * (1.0 - ((x - critical) / critical) ** 2)
        return np.where(x <= critical, down, -depth + slope * (x - critical) ** 1.0)

    return dz
