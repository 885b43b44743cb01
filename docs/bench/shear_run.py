"""Wall time of one direct shear run, as a user runs it: ``rockshear shear`` in a fresh
process (import, numba's cached kernels, consolidation, shearing, writing the file).

    python docs/bench/shear_run.py SPECIMEN.nc --strain 0.03 --repeat 3 --threads 1 2 \
        --label after

Each point is the median of ``--repeat`` runs of the same specimen to ``--strain`` (past the
start-up ramp), at 200 kPa and k = 1e8 N/m, with the config's other defaults. The step count
comes from the run file, so the time per step is wall time / steps (start-up included). The
1-minute load average before each run is written beside it, and the share of CPU time the
host stole over the row's runs (``host_steal_percent``, on a virtual machine): on a loaded
or stolen-from machine the figures mean little. Rows are appended to
docs/bench/shear_run.csv with the label and the git commit of the code that ran (``python
-c "import rockshear"`` decides which: set PYTHONPATH to time another checkout).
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
import yaml

from rockshear.bench.host import cpu_ticks, steal_percent, steal_share
from rockshear.bench.records import append_rows

HERE = Path(__file__).resolve().parent
CSV = HERE / "shear_run.csv"
FIELDS = [
    "label",
    "git_commit",
    "specimen",
    "strain",
    "threads",
    "time_step_safety",
    "repeats",
    "median_s",
    "min_s",
    "max_s",
    "steps",
    "us_per_step",
    "load_before",
    "host_steal_percent",
]


def one_run(specimen, strain, threads, folder, safety=None):
    config = folder / "config.yaml"
    engine = {"threads": threads} | ({"time_step_safety": safety} if safety else {})
    config.write_text(
        yaml.safe_dump(
            {"test": {"max_shear_strain": strain, "snapshot_strains": []}, "engine": engine}
        )
    )
    output = folder / "run.nc"
    output.unlink(missing_ok=True)
    command = [sys.executable, "-m", "rockshear.cli", "-q", "shear", "--config", str(config)]
    command += [
        str(specimen),
        "--normal-stress-kpa",
        "200",
        "--stiffness",
        "1e8",
        "-o",
        str(output),
    ]
    start = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True)
    seconds = time.perf_counter() - start
    with xr.open_dataset(output) as ds:
        return seconds, int(ds.attrs["steps"]), str(ds.attrs.get("git_commit", ""))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("specimen", type=Path)
    p.add_argument("--strain", type=float, default=0.03)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--threads", type=int, nargs="+", default=[1])
    p.add_argument("--label", default="")
    p.add_argument("--safety", type=float, default=None, help="engine.time_step_safety")
    p.add_argument(
        "--no-warm-up", action="store_true", help="numba's cache is already warm: no first run"
    )
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        if not args.no_warm_up:  # compile or load numba's cache outside the timing
            one_run(args.specimen, args.strain, max(args.threads), Path(tmp), args.safety)
        for threads in args.threads:
            load = os.getloadavg()[0]
            ticks = cpu_ticks()
            runs = [
                one_run(args.specimen, args.strain, threads, Path(tmp), args.safety)
                for _ in range(args.repeat)
            ]
            stolen = steal_share(ticks, cpu_ticks())
            seconds = [r[0] for r in runs]
            median = statistics.median(seconds)
            row = {
                "label": args.label,
                "git_commit": runs[0][2][:7],
                "specimen": args.specimen.name
                if args.specimen.parent.name == ""
                else f"{args.specimen.parent.name}/{args.specimen.name}",
                "strain": args.strain,
                "threads": threads,
                "time_step_safety": args.safety or "",
                "repeats": args.repeat,
                "median_s": round(median, 2),
                "min_s": round(min(seconds), 2),
                "max_s": round(max(seconds), 2),
                "steps": runs[0][1],
                "us_per_step": round(1e6 * median / runs[0][1], 1),
                "load_before": round(load, 2),
                "host_steal_percent": steal_percent(stolen),
            }
            append_rows(CSV, FIELDS, [row])
            print(row, flush=True)


if __name__ == "__main__":
    main()
