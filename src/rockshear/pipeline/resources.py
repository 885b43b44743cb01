"""Cluster resources of a job (runtime in minutes, memory in MB) from the size of its run.

The ``resources:`` of every simulation rule (the kinds of ``stages.JOBS``: specimens, campaign
and calibration runs, and the studies' specimens and runs) call these through the helpers in
workflow/rules/common.smk, so that a SLURM job asks for what its run needs.

Runtime
-------
A DEM job's cost is particle-steps (every step visits every clump)::

    seconds = STARTUP_S + N * steps / throughput
    runtime = ceil(RUNTIME_SAFETY * attempt * seconds / 60)   minutes

* ``N``, the clump count: the solid mass of the specimen over the mean parent mass,
  ``N = dry_density * L * W * H / (solid_density * pi/6 * E[d^3])``, with ``E[d^3]`` over
  the gradation's (truncated Gaussian or uniform) diameter distribution on [d_min, d_max].
* ``steps``: simulated time / time step. A shear run simulates consolidation
  (CONSOLIDATION_S, at most ``test.consolidation_max_time``) then
  ``(max_shear_strain + shear_ramp_strain) * width / v``, v the run's box velocity
  (``protocol.shear_rate``: at most shear_velocity, slower where the inertial number
  would exceed ``test.max_inertial_number``); a specimen simulates
  its preparation and settling, SPECIMEN_SIMULATED_S, at most SPECIMEN_STAGES x
  ``specimen.max_time``.
* the time step: ``engine.dt`` if set, else the engine's automatic step, estimated as
  ``time_step_safety * CLUMP_DT_FACTOR * sqrt(m_min / K)`` with ``m_min`` the mass of a
  d_min parent and ``K`` the series stiffness of a particle against a wall (the stiffer
  partner by default). CLUMP_DT_FACTOR is the rotational limit of the shipped templates
  (tests/pipeline/test_resources.py holds the estimate to the engine's critical step);
  custom templates may differ, which the safety factor and the retries' doubling cover.
* ``throughput`` (clump-steps per second, one core): the median over the finished jobs in
  the working directory that have a benchmark file (``s`` column) and an output, of
  ``N * steps / (s - WARM_STARTUP_S)``, N and steps read from the output's own attributes
  (so that a benchmark left by another configuration is still read right), jobs of at least
  MIN_BENCHMARK_S only (shorter ones are mostly start-up). Benchmarks and outputs are paired
  through the stages' path templates (``stages.JOBS``). Without any, DEFAULT_THROUGHPUT:
  specimen preparation is slower per clump-step than shearing (a highly stressed packing
  has more contacts per clump).
* STARTUP_S covers the interpreter, Snakemake's job start and a numba compile on a cold
  cache; a warm start costs WARM_STARTUP_S.

Memory
------
``mem_mb = ceil_100(MEM_SAFETY * attempt * (MEM_BASE_MB + MEM_PER_PARTICLE_MB * N))``: the
base is the interpreter with numpy, numba and xarray loaded, a specimen adds its packing
arrays. How these estimates compare with measured jobs: docs/benchmarks.md.
"""

import csv
import math
import statistics
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..protocol.shear_rate import run_shear_velocity
from ..protocol.time_step import run_time_step_safety
from . import stages

DEFAULT_THROUGHPUT = {"shear": 3.0e6, "specimen": 1.5e6}  # clump-steps per second, one core
STARTUP_S = 30.0  # interpreter + job start + a cold numba compile
WARM_STARTUP_S = 2.0  # the part of a benchmark's s that is not stepping (warm numba cache)
MIN_BENCHMARK_S = 10.0  # shorter benchmarks are mostly start-up: not used for the throughput
RUNTIME_SAFETY = 2.0
MIN_RUNTIME_MINUTES = 1
CLUMP_DT_FACTOR = 0.29  # automatic dt / (time_step_safety * sqrt(m_min / K)), shipped templates
CONSOLIDATION_S = 0.05  # simulated seconds of consolidation before shearing
SPECIMEN_SIMULATED_S = 5.0  # simulated seconds to prepare and settle a specimen
SPECIMEN_STAGES = 3  # preparation (deposition and compaction), settling: each at most max_time
MEM_BASE_MB = 300.0
MEM_PER_PARTICLE_MB = 0.5
MEM_SAFETY = 1.5


def _diameter_moment(gradation, specimen, power):
    """E[d^power] of the parent diameters of a gradation ({d_min, d_max}) under the
    specimen's (truncated Gaussian or uniform) distribution."""
    d_min, d_max = float(gradation["d_min"]), float(gradation["d_max"])
    if d_max <= d_min:
        return d_min**power
    d = np.linspace(d_min, d_max, 2001)
    if specimen.get("distribution", "gaussian") == "uniform":
        weight = np.ones_like(d)
    else:
        mean = 0.5 * (d_min + d_max)
        std = specimen.get("diameter_std_fraction", 0.25) * (d_max - d_min)
        weight = np.exp(-0.5 * ((d - mean) / std) ** 2)
    return float(np.sum(weight * d**power) / np.sum(weight))


def mean_cubed_diameter(gradation, specimen):
    """E[d^3] (m^3) of the parent diameters of a gradation ({d_min, d_max})."""
    return _diameter_moment(gradation, specimen, 3)


def particle_count(config, gradation, dry_density=None):
    """Expected number of clumps in a specimen of ``gradation`` (a name in the config) at
    ``dry_density`` (kg/m3; default the config's)."""
    specimen = config["specimen"]
    box = specimen["box"]
    density = stages.nominal_dry_density(config) if dry_density is None else dry_density
    target_mass = density * box["length"] * box["width"] * box["height"]
    mean_mass = (
        specimen["solid_density"]
        * math.pi
        / 6.0
        * mean_cubed_diameter(config["gradations"][gradation], specimen)
    )
    return max(1, round(target_mass / mean_mass))


def time_step(config, gradation, stiffness, safety=None):
    """The time step (s) of a run of ``gradation`` at particle stiffness ``stiffness`` (N/m),
    at ``safety`` x the critical step (default: the runs' factor at that stiffness)."""
    if config["engine"].get("dt"):
        return float(config["engine"]["dt"])
    d_min = float(config["gradations"][gradation]["d_min"])
    mass = config["specimen"]["solid_density"] * math.pi / 6.0 * d_min**3
    partner = stiffness * max(1.0, config["contact"]["wall_stiffness_factor"])
    series = stiffness * partner / (stiffness + partner)
    if safety is None:
        safety = run_time_step_safety(config["engine"], stiffness)
    return safety * CLUMP_DT_FACTOR * math.sqrt(mass / series)


def shear_velocity(config, gradation, normal_stress_kpa):
    """The box velocity (m/s) of a run of ``gradation`` at ``normal_stress_kpa``, for the
    nominal specimen (the box's height, the distribution's mean diameter)."""
    specimen = config["specimen"]
    return run_shear_velocity(
        config["test"],
        specimen["box"]["height"],
        _diameter_moment(config["gradations"][gradation], specimen, 1),
        specimen["solid_density"],
        1e3 * float(normal_stress_kpa),
    )


def shear_steps(config, gradation, stiffness, normal_stress_kpa):
    """Steps of one direct shear test: consolidation, then shearing to max_shear_strain."""
    test = config["test"]
    width = config["specimen"]["box"]["width"]
    shearing = (test["max_shear_strain"] + test["shear_ramp_strain"]) * width
    simulated = min(CONSOLIDATION_S, test["consolidation_max_time"])
    simulated += shearing / shear_velocity(config, gradation, normal_stress_kpa)
    return simulated / time_step(config, gradation, stiffness)


def specimen_steps(config, gradation):
    """Steps of one specimen generation (deposition, compaction, settling)."""
    simulated = min(SPECIMEN_SIMULATED_S, SPECIMEN_STAGES * config["specimen"]["max_time"])
    safety = config["specimen"]["time_step_safety"]
    return simulated / time_step(config, gradation, config["contact"]["stiffness"], safety)


def campaign_stiffness(config):
    """The campaign's particle stiffness; with 'calibrated', the stiffest candidate (the
    smallest time step: the longest run)."""
    value = config["campaign"]["stiffness"]
    if value == "calibrated":
        return max(float(k) for k in config["calibration"]["stiffnesses"])
    return float(value)


def job_size(config, kind, wildcards):
    """(clump count, steps) of a job of ``kind`` (a key of stages.JOBS) with ``wildcards``.

    The studies' jobs are sized as the campaign's: a preparation specimen or a porosity limit
    as a specimen of its gradation, the preparation calibration's at its sweep's gradation
    and density; their runs at the particle stiffness ``contact.stiffness``."""
    if kind not in stages.JOBS:
        raise ValueError(f"unknown job kind {kind!r}; allowed: {', '.join(stages.JOBS)}")
    density = None
    if kind in ("density_specimen", "density_run"):
        gradation = config["preparation_calibration"]["gradation"]
        density = float(wildcards.density)
    elif kind == "calibration":
        gradation = config["calibration"]["gradation"]
    else:
        gradation = wildcards.gradation
    count = particle_count(config, gradation, density)
    if kind in stages.SPECIMEN_JOBS:
        return count, specimen_steps(config, gradation)
    if kind == "campaign":
        stiffness = campaign_stiffness(config)
    elif kind == "calibration":
        stiffness = float(wildcards.stiffness)
    else:
        stiffness = float(config["contact"]["stiffness"])
    if kind == "density_run":
        sigma = config["preparation_calibration"]["normal_stress_kpa"]
    else:
        sigma = wildcards.sigma
    return count, shear_steps(config, gradation, stiffness, sigma)


def _benchmark_seconds(path):
    """Mean of the ``s`` column of a snakemake benchmark file, or None if unreadable."""
    try:
        with open(path, newline="") as f:
            values = [float(row["s"]) for row in csv.DictReader(f, delimiter="\t")]
    except (OSError, KeyError, ValueError, TypeError):
        return None
    return statistics.fmean(values) if values else None


def _measured_work(output, kind):
    """(clump count, steps) from a finished job's output attributes, or None."""
    try:
        import netCDF4

        with netCDF4.Dataset(output) as ds:
            if kind == "specimen":
                return float(ds.particle_count), float(ds.generation_steps)
            return float(ds.specimen_particle_count), float(ds.steps)
    except (OSError, AttributeError, ImportError, ValueError, RuntimeError):
        return None


def _benchmark_pairs(workdir, kind):
    """(benchmark file, output file) of the finished jobs of ``kind`` ('specimen': every
    specimen job of stages.SPECIMEN_JOBS, 'shear': every run of stages.RUN_JOBS) in
    ``workdir``, paired by the stage's path templates."""
    root = Path(workdir)
    for job in stages.SPECIMEN_JOBS if kind == "specimen" else stages.RUN_JOBS:
        template, benchmark = stages.JOBS[job][0], stages.job_benchmark(job)
        for tsv in sorted(root.glob(stages.template_glob(benchmark))):
            wildcards = stages.template_wildcards(benchmark, tsv.relative_to(root).as_posix())
            if wildcards is not None:
                yield tsv, root / template.format(**wildcards)


@lru_cache(maxsize=8)
def measured_throughput(workdir=".", kind="shear"):
    """Median clump-steps per second of the finished jobs of ``kind`` ('specimen' or
    'shear') with a benchmark file and an output in ``workdir``; None when there are none."""
    rates = []
    for tsv, output in _benchmark_pairs(workdir, kind):
        seconds = _benchmark_seconds(tsv)
        work = _measured_work(output, kind) if seconds and output.exists() else None
        if work and seconds >= MIN_BENCHMARK_S:
            rates.append(work[0] * work[1] / (seconds - WARM_STARTUP_S))
    return statistics.median(rates) if rates else None


def throughput(kind, workdir="."):
    """Clump-steps per second for a job of ``kind`` (stages.JOBS): measured here, else the
    default."""
    key = "specimen" if kind in stages.SPECIMEN_JOBS else "shear"
    return measured_throughput(str(workdir), key) or DEFAULT_THROUGHPUT[key]


def estimated_seconds(config, kind, wildcards, workdir="."):
    """Wall seconds of one job (no safety factor)."""
    count, steps = job_size(config, kind, wildcards)
    return STARTUP_S + count * steps / throughput(kind, workdir)


def runtime_minutes(config, kind, wildcards, attempt=1, workdir="."):
    """SLURM time limit (minutes) for a job; doubled, tripled, ... on retries."""
    seconds = RUNTIME_SAFETY * attempt * estimated_seconds(config, kind, wildcards, workdir)
    return max(MIN_RUNTIME_MINUTES, math.ceil(seconds / 60.0))


def mem_mb(config, kind, wildcards, attempt=1):
    """Memory (MB) for a job, rounded up to 100 MB; scaled by the attempt on retries."""
    count, _ = job_size(config, kind, wildcards)
    need = MEM_SAFETY * attempt * (MEM_BASE_MB + MEM_PER_PARTICLE_MB * count)
    return int(math.ceil(need / 100.0) * 100)
