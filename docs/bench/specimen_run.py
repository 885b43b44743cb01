"""Wall time of one specimen preparation, as a user runs it: ``rockshear specimen`` in a fresh
process (import, numba's cached kernels, placement, preparation, settling, writing the file).

    python docs/bench/specimen_run.py --gradation A --seed 1 --repeat 3 --label after

Each row is the median of ``--repeat`` preparations of the same specimen with the config's
defaults (``--config`` adds a config file). The step count and the neighbour-list rebuilds
come from the specimen file (``generation_steps``, ``generation_rebuilds`` where the code
records it), so the time per step is wall time / steps (start-up included). The 1-minute load
average before each row is written beside it, and the share of CPU time the host stole over
the row's runs (``host_steal_percent``, on a virtual machine): on a loaded or stolen-from
machine the figures mean little. Rows are appended to docs/bench/specimen_run.csv with the
label and the git commit of the code that ran (``python -c "import rockshear"`` decides which:
set PYTHONPATH to time another checkout).
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import xarray as xr

from rockshear.bench.host import cpu_ticks, steal_percent, steal_share
from rockshear.bench.records import append_rows

HERE = Path(__file__).resolve().parent
CSV = HERE / "specimen_run.csv"
FIELDS = [
    "label",
    "git_commit",
    "gradation",
    "seed",
    "method",
    "repeats",
    "median_s",
    "min_s",
    "max_s",
    "steps",
    "rebuilds",
    "us_per_step",
    "porosity",
    "max_preparation_stress_kpa",
    "load_before",
    "host_steal_percent",
]


def one_specimen(gradation, seed, folder, config=None):
    output = folder / "specimen.nc"
    output.unlink(missing_ok=True)
    command = [sys.executable, "-m", "rockshear.cli", "-q", "specimen"]
    command += ["--config", str(config)] if config else []
    command += ["--gradation", gradation, "--seed", str(seed), "-o", str(output)]
    start = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True)
    seconds = time.perf_counter() - start
    with xr.open_dataset(output) as ds:
        a = ds.attrs
        return seconds, {
            "git_commit": str(a.get("git_commit", ""))[:7],
            "method": a["preparation_method"],
            "steps": int(a["generation_steps"]),
            "rebuilds": int(a["generation_rebuilds"]) if "generation_rebuilds" in a else "",
            "porosity": round(float(a["porosity"]), 4),
            "max_preparation_stress_kpa": round(float(a["max_preparation_stress"]) / 1e3, 1),
        }


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--gradation", default="A")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--config", type=Path, default=None)
    p.add_argument("--label", default="")
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        load = os.getloadavg()[0]
        ticks = cpu_ticks()
        runs = [
            one_specimen(args.gradation, args.seed, Path(tmp), args.config)
            for _ in range(args.repeat)
        ]
        stolen = steal_share(ticks, cpu_ticks())
    seconds = [r[0] for r in runs]
    median = statistics.median(seconds)
    facts = runs[0][1]
    row = {
        "label": args.label,
        "gradation": args.gradation,
        "seed": args.seed,
        "repeats": args.repeat,
        "median_s": round(median, 2),
        "min_s": round(min(seconds), 2),
        "max_s": round(max(seconds), 2),
        "us_per_step": round(1e6 * median / facts["steps"], 1),
        "load_before": round(load, 2),
        "host_steal_percent": steal_percent(stolen),
        **facts,
    }
    append_rows(CSV, FIELDS, [row])
    print(row, flush=True)


if __name__ == "__main__":
    main()
