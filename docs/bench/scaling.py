"""Engine scaling: time per sphere-step and peak memory against N, and the thread speed-up.

    python docs/bench/scaling.py                  # 700, 7000, 30000; clumps, spheres; 1, 2 threads
    python docs/bench/scaling.py --parents 700 7000 --threads 1 2 --repeat 3
    python docs/bench/scaling.py --plot-only      # the figure again from scaling.csv

Each size is timed with the bodies renumbered by cell (the default, as specimens are) and in
placement order (random in space), on the same packing.

Each point is one ``rockshear bench --json`` process run alone (its ``max_rss_mb`` is that
process's peak memory), timing the same steps ``--repeat`` times from the same state and
reporting the median. The packing of each size is built first by an untimed call (cached in
~/.cache/rockshear/bench/; 30 000 clumps take several minutes once). The steps per point
shrink with N so that every point does about the same work (``--sphere-steps``). The
1-minute load average before each point is written beside it, and the share of CPU time the
host stole during the timed steps (``host_steal_percent``): on a loaded or stolen-from machine
the figures mean little (the 2-core reference machine must be otherwise idle).

Writes docs/bench/scaling.csv and docs/bench/scaling.png (next to this script).
"""

import argparse
import csv
import json
import os
import subprocess
import sys
from pathlib import Path

from rockshear.bench.host import steal_percent

HERE = Path(__file__).resolve().parent
CSV = HERE / "scaling.csv"
PNG = HERE / "scaling.png"
FIELDS = [
    "particles",
    "order",
    "parents",
    "bodies",
    "spheres",
    "threads",
    "steps",
    "repeats",
    "wall_s",
    "ns_per_sphere_step",
    "sphere_steps_per_s",
    "max_rss_mb",
    "contacts_per_sphere",
    "rebuilds",
    "load_before",
    "host_steal_percent",
]
MEMBERS = {"clumps": 3.5, "spheres": 1.0}  # spheres per particle, to size the steps


def bench(particles, parents, threads, steps, repeat, order="cell"):
    command = [
        sys.executable,
        "-m",
        "rockshear.cli",
        "bench",
        "--json",
        f"--particles={particles}",
        f"--parents={parents}",
        f"--threads={threads}",
        f"--steps={steps}",
        f"--repeat={repeat}",
        f"--order={order}",
    ]
    result = subprocess.run(command, capture_output=True, text=True, check=True)
    return json.loads(result.stdout)


def steps_for(particles, parents, sphere_steps):
    spheres = MEMBERS[particles] * parents
    return int(min(20_000, max(500, sphere_steps / spheres)))


def measure(args):
    rows = []
    for particles in args.particles:
        for parents in args.parents:
            # build (or load) the packing outside the timing, on the most threads
            bench(particles, parents, max(args.threads), 1, 1)
            steps = steps_for(particles, parents, args.sphere_steps)
            for order in args.orders:
                for threads in args.threads:
                    load = os.getloadavg()[0]
                    r = bench(particles, parents, threads, steps, args.repeat, order)
                    row = {k: r.get(k) for k in FIELDS}
                    row["ns_per_sphere_step"] = 1e9 / r["sphere_steps_per_s"]
                    row["load_before"] = load
                    row["host_steal_percent"] = steal_percent(r.get("host_steal"))
                    rows.append(row)
                    print(
                        f"{particles:8} N={parents:6} {order:9} threads={r['threads']} "
                        f"{row['ns_per_sphere_step']:6.1f} ns/sphere-step "
                        f"{r['max_rss_mb']:6.0f} MB  (load {load:.2f})",
                        flush=True,
                    )
                    write_csv(rows)  # as it goes: a long sweep keeps what it measured
    return rows


def write_csv(rows):
    with open(CSV, "w", newline="") as f:
        writer = csv.DictWriter(f, FIELDS)
        writer.writeheader()
        writer.writerows(rows)


def read_csv():
    with open(CSV, newline="") as f:
        rows = list(csv.DictReader(f))
    for row in rows:
        for k in FIELDS:
            if k not in ("particles", "order"):
                row[k] = float(row[k]) if row.get(k) not in (None, "") else float("nan")
    return rows


def plot(rows):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_t, ax_m, ax_s) = plt.subplots(1, 3, figsize=(13, 4))
    styles = {"clumps": "o-", "spheres": "s--"}
    kinds = sorted({r["particles"] for r in rows})
    orders = sorted({r["order"] for r in rows})
    default = [r for r in rows if r["order"] == "cell"]  # memory and threads: default order
    for kind in kinds:
        for order in orders:
            for threads in sorted({r["threads"] for r in rows if r["particles"] == kind}):
                pts = sorted(
                    (r["spheres"], r["ns_per_sphere_step"])
                    for r in rows
                    if r["particles"] == kind and r["threads"] == threads and r["order"] == order
                )
                if pts:
                    x, y = zip(*pts, strict=True)
                    ax_t.plot(
                        x,
                        y,
                        styles[kind],
                        alpha=1.0 if order == "cell" else 0.4,
                        label=f"{kind}, {order} order, {threads:g} thread(s)",
                    )
        one = sorted(
            (r["spheres"], r["max_rss_mb"])
            for r in default
            if r["particles"] == kind and r["threads"] == 1
        )
        if one:
            x, y = zip(*one, strict=True)
            ax_m.plot(x, y, styles[kind], label=kind)
        serial = {r["parents"]: r for r in default if r["particles"] == kind and r["threads"] == 1}
        speedup = sorted(
            (r["spheres"], serial[r["parents"]]["wall_s"] / r["wall_s"])
            for r in default
            if r["particles"] == kind and r["threads"] == 2 and r["parents"] in serial
        )
        if speedup:
            x, y = zip(*speedup, strict=True)
            ax_s.plot(x, y, styles[kind], label=kind)
    ax_t.set(xscale="log", xlabel="spheres", ylabel="ns per sphere-step", title="time")
    ax_m.set(xscale="log", yscale="log", xlabel="spheres", ylabel="peak RSS, MB", title="memory")
    ax_s.set(xscale="log", xlabel="spheres", ylabel="speed-up, 2 threads / 1", title="threads")
    ax_s.axhline(1.7, color="0.6", lw=0.8, ls=":")
    ax_t.set_ylim(bottom=0)
    ax_s.set_ylim(0.5, 2.1)
    for ax in (ax_t, ax_m, ax_s):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    loads = [r["load_before"] for r in rows]
    fig.suptitle(
        f"rockshear bench, medians of {int(rows[0]['repeats'])}; "
        f"1-min load before the points {min(loads):.1f}-{max(loads):.1f}",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(PNG, dpi=120)
    print(f"wrote {CSV} and {PNG}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--parents", type=int, nargs="+", default=[700, 7000, 30000])
    parser.add_argument("--particles", nargs="+", default=["clumps", "spheres"])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument(
        "--orders",
        nargs="+",
        default=["cell", "placement"],
        choices=["cell", "placement"],
        help="body orders to time (rockshear bench --order)",
    )
    parser.add_argument(
        "--sphere-steps", type=float, default=1e8, help="work per point (default 1e8)"
    )
    parser.add_argument("--plot-only", action="store_true", help="replot scaling.csv")
    args = parser.parse_args(argv)
    rows = read_csv() if args.plot_only else measure(args)
    if rows and not args.plot_only:
        rows = read_csv()  # the types the plot reads
    plot(rows)


if __name__ == "__main__":
    main()
