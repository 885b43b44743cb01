"""Rate study: the shearing velocity at which halving it changes the peak by < 5 %.

Gradation A, 50 kPa, seeds 1 and 2, velocities 0.1, 0.05, 0.025 m/s, sheared to 8 % strain
(the peak of these dense specimens comes well before). Peak = maximum of the shear stress
smoothed by a 5-record centred moving average (rockshear.analysis.strength.peak_strength).
Writes a CSV and prints a markdown table.

    snakemake --cores 2 rate_study      # results/studies/rate_study.csv (not part of `all`)
    python workflow/scripts/rate_study.py OUTDIR [--seeds 1 2] [--velocities 0.1 0.05 0.025]
"""

import argparse
import sys
from pathlib import Path

import pandas as pd
import xarray as xr

from rockshear.analysis.strength import peak_strength
from rockshear.pipeline.config import validate
from rockshear.runs import make_specimen, run_direct_shear


def peak(path, window=5):
    with xr.open_dataset(path) as run:
        return float(peak_strength(run, window, dim="record")["peak_shear_strength"])


def main(outdir, seeds=(1, 2), velocities=(0.1, 0.05, 0.025), normal_stress_kpa=50.0):
    """Specimens, runs and the two tables in ``outdir`` (runs already there are reused)."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    rows = []
    for seed in seeds:
        specimen = outdir / f"A_seed{seed}.nc"
        if not specimen.exists():
            make_specimen(validate({}), "A", seed, specimen)
        for v in velocities:
            config = validate({"test": {"shear_velocity": v, "max_shear_strain": 0.08}})
            run = outdir / f"A_seed{seed}_{normal_stress_kpa:g}kPa_v{v:g}.nc"
            if not run.exists():
                run_direct_shear(config, specimen, normal_stress_kpa, 1e8, run)
            with xr.open_dataset(run) as ds:
                inertial_number = float(ds.attrs["inertial_number"])
            rows.append(
                {
                    "seed": seed,
                    "velocity_m_s": v,
                    "peak_kpa": peak(run) / 1e3,
                    "inertial_number": inertial_number,
                }
            )
    table = pd.DataFrame(rows)
    mean = table.groupby("velocity_m_s")["peak_kpa"].mean().sort_index(ascending=False)
    summary = pd.DataFrame({"mean_peak_kpa": mean})
    summary["change_when_halved"] = mean.shift(-1) / mean - 1.0
    table.to_csv(outdir / "rate_study_runs.csv", index=False)
    summary.to_csv(outdir / "rate_study.csv")
    print(table.to_string(index=False))
    print(summary.to_string())


def _command_line():
    parser = argparse.ArgumentParser()
    parser.add_argument("outdir", type=Path)
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--velocities", type=float, nargs="+", default=[0.1, 0.05, 0.025])
    parser.add_argument("--normal-stress-kpa", type=float, default=50.0)
    args = parser.parse_args()
    main(args.outdir, args.seeds, args.velocities, args.normal_stress_kpa)


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stdout = sys.stderr = open(sm.log[0], "w", buffering=1)
    main(
        Path(sm.output.summary).parent,
        sm.params.seeds,
        sm.params.velocities,
        sm.params.normal_stress_kpa,
    )
elif __name__ == "__main__":
    _command_line()
