"""Makespan of a finished campaign on N cores or a cluster, from its benchmark files.

Snakemake writes one benchmark file per job (``benchmark:`` of the rules); its ``s`` column
is the job's wall time in seconds (the mean is taken when a file has several rows). A job's
name is its benchmark path below BENCHMARK_DIR without ``.tsv``; its kind and wildcards are
read back through the templates of pipeline/stages.py (``stages.JOBS``, ``stages.GATHERS``),
the same the rules write them by. The dependencies:

* a run (``stages.RUN_JOBS``) needs its specimen: the specimen job of the same wildcards
  (a calibration run: the calibration gradation's specimen of its seed); with
  ``campaign.stiffness: calibrated`` a campaign run also needs the calibration's choice;
* with ``specimen.dry_density: calibrated`` a specimen (not those of the density sweep)
  needs the preparation calibration;
* a gathering job (the two aggregations, the preparation study, the preparation
  calibration, the material limits) needs every job of the kinds it gathers;
* the rate study runs its own simulations: it needs nothing;
* anything else (analysis, figures, VTK) needs both aggregations.

A dependency without a benchmark file (a job that was not run) is dropped.

The jobs are placed by list scheduling: whenever a core is free, the ready job (all its
dependencies finished) with the longest time starts on it (longest processing time first,
ties by name). This is what a greedy scheduler such as Snakemake's does, at its best; it is
not always optimal (jobs 3, 3, 2, 2, 2 on 2 cores: 7 against the optimum 6), so the lower
bounds are printed next to it: the total work over the cores, and the critical path (the
longest chain of dependent jobs). No schedule beats the larger of the two.

On a cluster of K nodes x C cores every job (one core each) also pays a fixed overhead
(``job_overhead_s``, default DEFAULT_JOB_OVERHEAD_S: submission, the scheduler's cycle, the
job's own Snakemake start and the executor's status polling), counted as occupying its
core. Memory is not a constraint here (each run needs well under a GB).

Threads (``engine.threads``, ``--threads-per-job T``): the benchmarks are taken as one-thread
times. With T threads a simulation job (a specimen or a run) takes its time over the
speed-up 1 + (T - 1) e, e the parallel efficiency (``--parallel-efficiency``; measure it
with ``docs/bench/shear_run.py --threads 1 2``), and Snakemake, every job asking for T cores, runs
floor(N / T) of them at once on N cores (T capped at N, as Snakemake does). The other jobs
(aggregation, analysis) keep their time and also take a slot of T cores: a small
overestimate, they are short.
"""

import csv
import heapq
import math
import statistics
import string
from dataclasses import dataclass, field
from pathlib import Path

from . import stages
from .config import validate

DEFAULT_JOB_OVERHEAD_S = 30.0
DEFAULT_CORES_PER_NODE = 2
# a whole gradation-A run on 2 threads (the team of dem/team.py): 1.69x, a median of 6
# rounds on a quiet 2-vCPU host (1.39-1.75x), 1.18-1.58x in a slow phase of the same host
# (docs/benchmarks.md); pass your machine's own
DEFAULT_PARALLEL_EFFICIENCY = 0.7


@dataclass(frozen=True)
class Job:
    name: str  # the benchmark path below BENCHMARK_DIR, without .tsv
    seconds: float
    deps: tuple = ()


@dataclass
class Schedule:
    makespan: float
    start: dict = field(default_factory=dict)  # job name -> start time, s
    slot: dict = field(default_factory=dict)  # job name -> core index


def read_benchmarks(folder):
    """{job name: wall seconds} of every benchmark TSV below ``folder`` (recursively)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"BENCHMARK_DIR: not a folder: {folder}")
    times = {}
    for path in sorted(folder.rglob("*.tsv")):
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f, delimiter="\t"))
        if not rows or "s" not in rows[0]:
            raise ValueError(f"{path}: not a snakemake benchmark file (no 's' column)")
        times[path.relative_to(folder).with_suffix("").as_posix()] = statistics.fmean(
            float(row["s"]) for row in rows
        )
    if not times:
        raise ValueError(f"BENCHMARK_DIR: no benchmark files (*.tsv) below {folder}")
    return times


CALIBRATION_CHOICE = "analysis/calibration_choice"  # writes stages.SELECTED_STIFFNESS
DENSITY_CHOICE = "studies/calibrate_preparation"  # writes stages.CALIBRATED_DENSITY
RATE_STUDY = "studies/rate_study"
AGGREGATES = ("aggregate/campaign", "aggregate/calibration")
# the specimen each kind of run shears
SPECIMEN_OF = {
    "campaign": "specimen",
    "calibration": "specimen",
    "preparation_run": "preparation_specimen",
    "density_run": "density_specimen",
}


def job_template(kind):
    """The job names of a kind of stages.JOBS: its benchmark template below benchmarks/."""
    return stages.job_benchmark(kind).removeprefix("benchmarks/").removesuffix(".tsv")


def job_kind(name):
    """(kind, wildcards) of a job name: a kind of stages.JOBS with its wildcards, 'gather'
    (stages.GATHERS) or 'study' (the rate study) with {}, else ('other', {})."""
    for kind in stages.JOBS:
        wildcards = stages.template_wildcards(job_template(kind), name)
        if wildcards is not None:
            return kind, wildcards
    if name in stages.GATHERS:
        return "gather", {}
    if name == RATE_STUDY:
        return "study", {}
    return "other", {}


def kind_of(name):
    return job_kind(name)[0]


def _gathers(name, kind, wildcards, config):
    """Whether the gathering job ``name`` waits for a job of ``kind`` with ``wildcards``."""
    if kind not in stages.GATHERS[name]:
        return False
    if name == "aggregate/calibration" and kind == "campaign":  # the runs it shares
        gradation = config["calibration"]["gradation"]
        return wildcards["gradation"] == gradation and any(
            path == stages.campaign_run_path(gradation, wildcards["sigma"], int(wildcards["seed"]))
            for _, path in stages.calibration_runs(config)
        )
    if name == "studies/material_limits" and kind == "campaign":  # stages.critical_state_runs
        limits = config["material_limits"]
        return wildcards["gradation"] in limits["gradations"] and wildcards[
            "sigma"
        ] == stages.stress_label(limits["critical_state_stress_kpa"])
    return True


def _dependencies(name, kinds, config):
    kind, wildcards = kinds[name]
    if kind in SPECIMEN_OF:
        specimen = SPECIMEN_OF[kind]
        fields = [f for _, f, _, _ in string.Formatter().parse(job_template(specimen)) if f]
        values = {f: wildcards.get(f) for f in fields}
        if kind == "calibration":
            values["gradation"] = config["calibration"]["gradation"]
        deps = [job_template(specimen).format(**values)]
        if kind == "campaign" and config["campaign"]["stiffness"] == "calibrated":
            deps += [CALIBRATION_CHOICE, "aggregate/calibration"]
        return deps
    if kind in stages.SPECIMEN_JOBS:
        calibrated = config["specimen"]["dry_density"] == "calibrated"
        return [DENSITY_CHOICE] if calibrated and kind != "density_specimen" else []
    if kind == "gather":
        return sorted(n for n, (k, w) in kinds.items() if _gathers(name, k, w, config))
    if kind == "other":
        return list(AGGREGATES)
    return []


def campaign_jobs(times, config=None):
    """Jobs with their dependencies (see the module doc) from {job name: seconds}, for the
    campaign of ``config`` (validated; default: the schema's defaults)."""
    config = validate({}) if config is None else config
    kinds = {name: job_kind(name) for name in times}
    jobs = []
    for name, seconds in sorted(times.items()):
        deps = _dependencies(name, kinds, config)
        jobs.append(Job(name, seconds, tuple(d for d in deps if d in times and d != name)))
    return jobs


def _check(jobs):
    names = {job.name for job in jobs}
    if len(names) != len(jobs):
        raise ValueError("duplicate job names")
    for job in jobs:
        if job.seconds < 0:
            raise ValueError(f"{job.name}: negative time {job.seconds}")
        missing = set(job.deps) - names
        if missing:
            raise ValueError(f"{job.name}: unknown dependencies {sorted(missing)}")


def list_schedule(jobs, cores, overhead=0.0):
    """Longest-processing-time-first list schedule of ``jobs`` on ``cores`` identical cores;
    each job occupies its core for ``overhead`` + its time."""
    if cores < 1:
        raise ValueError(f"cores must be at least 1, got {cores}")
    _check(jobs)
    by_name = {job.name: job for job in jobs}
    waiting = {job.name: len(set(job.deps)) for job in jobs}
    dependents = {job.name: [] for job in jobs}
    for job in jobs:
        for dep in set(job.deps):
            dependents[dep].append(job.name)
    ready = [(-by_name[n].seconds, n) for n, count in waiting.items() if count == 0]
    heapq.heapify(ready)
    free = list(range(cores))  # free core indices (lowest first)
    running = []  # (finish time, name, core)
    schedule = Schedule(0.0)
    now = 0.0
    while ready or running:
        while ready and free:
            _, name = heapq.heappop(ready)
            core = heapq.heappop(free)
            schedule.start[name], schedule.slot[name] = now, core
            heapq.heappush(running, (now + overhead + by_name[name].seconds, name, core))
        if not running:
            raise ValueError("dependency cycle among the jobs")
        now = running[0][0]
        while running and running[0][0] <= now:
            _, name, core = heapq.heappop(running)
            heapq.heappush(free, core)
            for other in dependents[name]:
                waiting[other] -= 1
                if waiting[other] == 0:
                    heapq.heappush(ready, (-by_name[other].seconds, other))
    if len(schedule.start) != len(jobs):
        raise ValueError("dependency cycle among the jobs")
    schedule.makespan = now
    return schedule


def critical_path(jobs, overhead=0.0):
    """(length in s, [job names]) of the longest chain of dependent jobs."""
    _check(jobs)
    by_name = {job.name: job for job in jobs}
    finish, best_dep = {}, {}

    def visit(name, trail=()):
        if name in finish:
            return finish[name]
        if name in trail:
            raise ValueError("dependency cycle among the jobs")
        job = by_name[name]
        longest, via = 0.0, None
        for dep in job.deps:
            t = visit(dep, (*trail, name))
            if t > longest:
                longest, via = t, dep
        finish[name], best_dep[name] = longest + overhead + job.seconds, via
        return finish[name]

    for job in jobs:
        visit(job.name)
    if not finish:
        return 0.0, []
    end = max(finish, key=lambda n: (finish[n], n))
    chain = [end]
    while best_dep[chain[-1]] is not None:
        chain.append(best_dep[chain[-1]])
    return finish[end], chain[::-1]


def threaded(jobs, threads, efficiency=DEFAULT_PARALLEL_EFFICIENCY):
    """The jobs as they run with ``threads`` threads each (see the module doc): a
    simulation job's time over 1 + (threads - 1) * efficiency, the others unchanged."""
    if threads < 1:
        raise ValueError(f"threads must be at least 1, got {threads}")
    if not 0.0 < efficiency <= 1.0:
        raise ValueError(f"parallel efficiency must be in (0, 1], got {efficiency}")
    speedup = 1.0 + (threads - 1) * efficiency
    simulations = (*stages.RUN_JOBS, *stages.SPECIMEN_JOBS)
    return [
        Job(j.name, j.seconds / speedup, j.deps) if kind_of(j.name) in simulations else j
        for j in jobs
    ]


def threaded_makespan(jobs, cores, threads, efficiency=DEFAULT_PARALLEL_EFFICIENCY, overhead=0.0):
    """Makespan on ``cores`` cores with ``threads`` threads per job: floor(cores / T) slots
    of T = min(threads, cores) cores each."""
    t = min(threads, cores)
    return list_schedule(threaded(jobs, t, efficiency), cores // t, overhead).makespan


def lower_bound(jobs, cores, overhead=0.0):
    """max(total work / cores, critical path): no schedule on ``cores`` is shorter."""
    work = sum(job.seconds + overhead for job in jobs)
    return max(work / cores, critical_path(jobs, overhead)[0])


def _clock(seconds):
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


def default_core_counts(jobs):
    """1, 2, 4, ... up to the first count that reaches the critical path (more cores cannot
    help) or has a core per job."""
    path = critical_path(jobs)[0]
    counts = [1]
    while counts[-1] < len(jobs) and list_schedule(jobs, counts[-1]).makespan > path + 1e-9:
        counts.append(counts[-1] * 2)
    return counts


def report(
    jobs,
    cores=None,
    nodes=None,
    cores_per_node=DEFAULT_CORES_PER_NODE,
    overhead=DEFAULT_JOB_OVERHEAD_S,
    source="",
    threads=1,
    efficiency=DEFAULT_PARALLEL_EFFICIENCY,
):
    """The text the CLI prints: the campaign's jobs, a table over core counts and one over
    cluster sizes; with ``threads`` > 1 each gets a column with that many threads per job."""
    counts = {k: 0 for k in (*stages.JOBS, "gather", "study", "other")}
    for job in jobs:
        counts[kind_of(job.name)] += 1
    counts = {k: n for k, n in counts.items() if n}
    work = sum(job.seconds for job in jobs)
    longest = max(jobs, key=lambda j: (j.seconds, j.name))
    path, chain = critical_path(jobs)
    lines = [
        f"{len(jobs)} jobs{' from ' + source if source else ''}: "
        + ", ".join(f"{n} {k}" for k, n in counts.items()),
        f"total work {work:.0f} s ({_clock(work)}); longest job {longest.seconds:.0f} s "
        f"({longest.name})",
        f"critical path {path:.0f} s ({_clock(path)}): {' -> '.join(chain)}",
        "",
        "on N cores (list scheduling, longest job first; no per-job overhead)",
        f"{'cores':>6} {'makespan':>10} {'h:mm:ss':>8} {'bound':>8} {'speed-up':>9} "
        f"{'efficiency':>10}" + (f" {f'{threads} threads':>12}" if threads > 1 else ""),
    ]
    for n in cores or default_core_counts(jobs):
        span = list_schedule(jobs, n).makespan
        bound = lower_bound(jobs, n)
        speedup = work / span if span else math.inf
        lines.append(
            f"{n:>6} {span:>9.0f}s {_clock(span):>8} {bound:>7.0f}s {speedup:>9.2f} "
            f"{speedup / n:>10.0%}"
            + (f" {threaded_makespan(jobs, n, threads, efficiency):>11.0f}s" if threads > 1 else "")
        )
    lines += [
        "",
        f"on a cluster of K nodes x {cores_per_node} cores, {overhead:g} s overhead per job",
        f"{'nodes':>6} {'cores':>6} {'makespan':>10} {'h:mm:ss':>8} {'bound':>8} {'speed-up':>9}"
        + (f" {f'{threads} threads':>12}" if threads > 1 else ""),
    ]
    t = min(threads, cores_per_node)  # a job's threads stay on one node
    for k in nodes or [1, 2, 4, 8]:
        n = k * cores_per_node
        span = list_schedule(jobs, n, overhead).makespan
        bound = lower_bound(jobs, n, overhead)
        with_threads = ""
        if threads > 1:
            slots = k * (cores_per_node // t)
            span_t = list_schedule(threaded(jobs, t, efficiency), slots, overhead).makespan
            with_threads = f" {span_t:>11.0f}s"
        lines.append(
            f"{k:>6} {n:>6} {span:>9.0f}s {_clock(span):>8} {bound:>7.0f}s {work / span:>9.2f}"
            + with_threads
        )
    lines.append(
        "(speed-up: total work / makespan; bound: max(work / cores, critical path), "
        "overhead included on the cluster)"
    )
    if threads > 1:
        lines.append(
            f"({threads} threads: simulation jobs at {1 + (threads - 1) * efficiency:.2f}x "
            f"(parallel efficiency {efficiency:g}), floor(cores / threads) jobs at once)"
        )
    return "\n".join(lines)


def main(
    folder,
    cores=None,
    nodes=None,
    cores_per_node=DEFAULT_CORES_PER_NODE,
    overhead=DEFAULT_JOB_OVERHEAD_S,
    config=None,
    threads=1,
    efficiency=DEFAULT_PARALLEL_EFFICIENCY,
):
    """The ``rockshear makespan`` command: prints the report."""
    jobs = campaign_jobs(read_benchmarks(folder), config)
    print(
        report(
            jobs,
            cores,
            nodes,
            cores_per_node,
            overhead,
            source=str(folder),
            threads=threads,
            efficiency=efficiency,
        )
    )
