"""Rate study: the shearing velocity at which halving it changes the peak by < 5 %.

Gradation A, 50 kPa, seeds 1 and 2, velocities 0.1, 0.05, 0.025 m/s, sheared to 8 % strain
(the peak of these dense specimens comes well before). Peak = maximum of the shear stress
smoothed by a 5-record centred moving average (rockshear.analysis.strength.peak_strength).
Writes a CSV and prints a markdown table.

    python workflow/scripts/rate_study.py OUTDIR [--seeds 1 2] [--velocities 0.1 0.05 0.025]
"""

import argparse
from pathlib import Path

import pandas as pd
import xarray as xr

from rockshear.analysis.strength import peak_strength
from rockshear.pipeline.config import validate
from rockshear.runs import make_specimen, run_direct_shear


def peak(path, window=5):
    with xr.open_dataset(path) as run:
        return float(peak_strength(run, window, dim="record")["peak_shear_strength"])


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("outdir", type=Path)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--velocities", type=float, nargs="+", default=[0.1, 0.05, 0.025])
    parser.add_argument("--normal-stress-kpa", type=float, default=50.0)
    args = parser.parse_args()
    rows = []
    for seed in args.seeds:
        specimen = args.outdir / f"A_seed{seed}.nc"
        if not specimen.exists():
            make_specimen(validate({}), "A", seed, specimen)
        for v in args.velocities:
            config = validate({"test": {"shear_velocity": v, "max_shear_strain": 0.08}})
            run = args.outdir / f"A_seed{seed}_{args.normal_stress_kpa:g}kPa_v{v:g}.nc"
            if not run.exists():
                run_direct_shear(config, specimen, args.normal_stress_kpa, 1e8, run)
            ds = xr.open_dataset(run)
            rows.append(
                {
                    "seed": seed,
                    "velocity_m_s": v,
                    "peak_kpa": peak(run) / 1e3,
                    "inertial_number": float(ds.attrs["inertial_number"]),
                }
            )
    table = pd.DataFrame(rows)
    mean = table.groupby("velocity_m_s")["peak_kpa"].mean().sort_index(ascending=False)
    summary = pd.DataFrame({"mean_peak_kpa": mean})
    summary["change_when_halved"] = mean.shift(-1) / mean - 1.0
    table.to_csv(args.outdir / "rate_study_runs.csv", index=False)
    summary.to_csv(args.outdir / "rate_study.csv")
    print(table.to_string(index=False))
    print(summary.to_string())


if __name__ == "__main__":
    main()
