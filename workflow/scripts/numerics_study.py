"""Numerics study: does a larger time step (or a faster shear) change the answers?

For every gradation, normal stress and seed, the same specimen is sheared at each
``engine.time_step_safety`` factor and each ``test.shear_velocity``. Each run gives its peak,
largest compression, strain at it, dilation at the end, energy balance error, base load
ratio at the peak, whether its consolidation came to rest, wall time and step count
(``numerics_study_runs.csv``). Each setting is
then compared with a reference on the replicate means (factors: against the first factor;
velocities: each against half of it, as the rate study asks), over the seeds whose runs pass
the base load gate at both settings (a wedged run is a different realisation of the box, not
of the numerics): the change of the mean, the 95 % interval of the paired differences, and
the reference's own seed-to-seed interval (``numerics_study.csv``). A setting keeps the
answers when every mean change lies within the reference's 95 % interval, its energy
balance error stays under 1 % and every consolidation came to rest.

    python workflow/scripts/numerics_study.py OUTDIR --safety 0.5 0.75 1.0 \
        --gradations A B C --stresses 50 200 --seeds 1 2 3 4 [--specimens results/specimens]
    snakemake --cores 2 rate_study          # results/studies/rate_study/
    snakemake --cores 2 time_step_study     # results/studies/time_step_study/

Specimens found in ``--specimens/GRADATION/seedN.nc`` are reused (they must come from the
default config); missing ones are made in OUTDIR. Runs already in OUTDIR are reused.
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from rockshear.analysis.numerics import compare_settings, markdown_table
from rockshear.analysis.preparation import run_row
from rockshear.pipeline.config import validate
from rockshear.runs import make_specimen, run_direct_shear


def specimen_path(outdir, specimens, gradation, seed):
    shared = specimens / gradation / f"seed{seed}.nc" if specimens else None
    if shared is not None and shared.exists():
        return shared
    path = outdir / "specimens" / f"{gradation}_seed{seed}.nc"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        make_specimen(validate({}), gradation, seed, path)
    return path


def run_once(outdir, specimen, gradation, seed, stress, safety, velocity):
    """One run's row; the run file is made if missing (its wall time then measured)."""
    config = validate(
        {
            # the factor at every stiffness (protocol/time_step.py)
            "engine": {"time_step_safety": safety, "soft_contact_time_step_safety": safety},
            # each velocity as given: the rate study measures what the cap guards against
            "test": {"shear_velocity": velocity, "max_inertial_number": None},
        }
    )
    path = outdir / "runs" / f"{gradation}_seed{seed}_{stress:g}kPa_f{safety:g}_v{velocity:g}.nc"
    path.parent.mkdir(parents=True, exist_ok=True)
    timing = path.with_suffix(".seconds")
    if not path.exists():
        start = time.perf_counter()
        run_direct_shear(config, specimen, stress, config["campaign"]["stiffness"], path)
        timing.write_text(f"{time.perf_counter() - start:.1f}\n")
    seconds = float(timing.read_text()) if timing.exists() else np.nan
    box_width = config["specimen"]["box"]["width"]
    with xr.open_dataset(path) as ds:
        ds = ds.load()
        row = run_row(ds, config["analysis"]["smoothing_records"], box_width)
        a = ds.attrs
        row.update(
            energy_balance_error=float(a["energy_balance_error_max"]),
            base_load_ratio_at_peak=float(a["base_load_ratio_at_peak"]),
            inertial_number=float(a["inertial_number"]),
            time_step=float(a["time_step"]),
            steps=int(a["steps"]),
            quality=str(a["quality"]),
            consolidation_converged=bool(a["consolidation_converged"]),
        )
    limit = config["test"]["quality_gates"]["base_load_ratio"]
    row.update(
        gradation=gradation,
        seed=seed,
        normal_stress_kpa=stress,
        time_step_safety=safety,
        shear_velocity=velocity,
        wedged=bool(not row["base_load_ratio_at_peak"] <= limit),
        wall_s=seconds,
    )
    return row


def progress_line(r):
    return (
        f"{r['gradation']} seed {r['seed']} {r['normal_stress_kpa']:g} kPa "
        f"f={r['time_step_safety']:g} v={r['shear_velocity']:g}: peak {r['peak_kpa']:.0f} kPa, "
        f"compression {r['max_compression_mm']:.2f} mm, base {r['base_load_ratio_at_peak']:.2f}, "
        f"{r['wall_s']:.0f} s"
    )


def main(args):
    outdir = args.outdir
    rows = []
    for gradation in args.gradations:
        for seed in args.seeds:
            specimen = specimen_path(outdir, args.specimens, gradation, seed)
            for stress in args.stresses:
                for safety in args.safety:
                    for velocity in args.velocities:
                        rows.append(
                            run_once(outdir, specimen, gradation, seed, stress, safety, velocity)
                        )
                        print(progress_line(rows[-1]), flush=True)
    runs = pd.DataFrame(rows)
    runs.to_csv(outdir / "numerics_study_runs.csv", index=False)
    if len(args.velocities) > 1:
        # the rate study: each velocity against half of it, at the first factor
        speeds = sorted(args.velocities)
        pairs = []
        for v in speeds:
            if v / 2 in speeds:
                pair = runs[runs.shear_velocity.isin([v / 2, v])]
                table = compare_settings(pair, (args.safety[0], v / 2))
                pairs.append(table[table.shear_velocity == v])
        table = pd.concat(pairs)
    else:
        table = compare_settings(runs, (args.safety[0], args.velocities[0]))
    table.to_csv(outdir / "numerics_study.csv", index=False)
    (outdir / "numerics_study.md").write_text(markdown_table(table) + "\n")
    print(markdown_table(table))


def _command_line():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("outdir", type=Path)
    p.add_argument("--safety", type=float, nargs="+", default=[0.5, 0.75, 1.0])
    p.add_argument("--velocities", type=float, nargs="+", default=[0.025])
    p.add_argument("--gradations", nargs="+", default=["A", "B", "C"])
    p.add_argument("--stresses", type=float, nargs="+", default=[50.0, 200.0])
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    p.add_argument("--specimens", type=Path, default=None)
    args = p.parse_args()
    args.outdir.mkdir(parents=True, exist_ok=True)
    main(args)


if "snakemake" in globals():
    sm = snakemake  # noqa: F821 (snakemake global)
    sys.stdout = sys.stderr = open(sm.log[0], "w", buffering=1)
    outdir = Path(sm.output.summary).parent
    outdir.mkdir(parents=True, exist_ok=True)
    main(
        argparse.Namespace(
            outdir=outdir,
            safety=sm.params.safety,
            velocities=sm.params.velocities,
            gradations=sm.params.gradations,
            stresses=sm.params.stresses,
            seeds=sm.params.seeds,
            specimens=Path(sm.input.specimens[0]).parent.parent,
        )
    )
elif __name__ == "__main__":
    _command_line()
