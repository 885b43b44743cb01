"""Cluster resources follow the size of a run: particle count, steps, measured throughput."""

import copy
import math
from pathlib import Path
from types import SimpleNamespace

import netCDF4
import numpy as np
import pytest

from rockshear.dem.scene import Scene
from rockshear.dem.timestep import critical_time_step
from rockshear.pipeline import resources, stages
from rockshear.pipeline.config import load_config
from rockshear.protocol.specimen import parent_diameters
from rockshear.protocol.templates import default_templates
from rockshear.protocol.time_step import run_time_step_safety

STUDY = load_config(Path(__file__).resolve().parents[2] / "config" / "config.yaml")


def _engine_time_step(config, gradation, stiffness):
    """The engine's automatic step for the smallest parents of a gradation: one clump of each
    default template at d_min next to a wall, through the engine's own critical step."""
    d_min = config["gradations"][gradation]["d_min"]
    scene = Scene((-1, -1, -1), (1, 1, 1))
    material = dict(normal_stiffness=stiffness, shear_stiffness=stiffness)
    for k, template in enumerate(default_templates()):
        scene.add_template(template)
        volume = math.pi / 6.0 * d_min**3
        density = config["specimen"]["solid_density"]
        scene.add_clump(template.name, (0.2 * k - 0.3, 0, 0), volume, density, **material)
    wall_stiffness = config["contact"]["wall_stiffness_factor"] * stiffness
    scene.add_wall((0, 0, -0.5), (0, 0, 1), (1, 0, 0), 1, 1, normal_stiffness=wall_stiffness)
    critical, _ = critical_time_step(*scene.build())
    return run_time_step_safety(config["engine"], stiffness) * critical


@pytest.mark.parametrize("gradation", ["A", "B", "C"])
def test_particle_count_estimate_matches_the_specimen_recipe(gradation):
    """Against the diameters specimen generation draws (its own truncated Gaussian)."""
    specimen, box = STUDY["specimen"], STUDY["specimen"]["box"]
    d = STUDY["gradations"][gradation]
    target_mass = specimen["dry_density"] * box["length"] * box["width"] * box["height"]
    counts = [
        len(
            parent_diameters(
                d["d_min"],
                d["d_max"],
                specimen["distribution"],
                specimen["diameter_std_fraction"],
                target_mass,
                specimen["solid_density"],
                np.random.default_rng(seed),
            )
        )
        for seed in range(8)
    ]
    assert resources.particle_count(STUDY, gradation) == pytest.approx(np.mean(counts), rel=0.03)


@pytest.mark.parametrize("gradation", ["A", "B", "C"])
def test_time_step_estimate_matches_the_engine_critical_step(gradation):
    expected = _engine_time_step(STUDY, gradation, 1e8)
    assert resources.time_step(STUDY, gradation, 1e8) == pytest.approx(expected, rel=0.05)


def write_run(root, folder, seconds, clumps, steps):
    bench = root / "benchmarks" / folder / "seed1.tsv"
    bench.parent.mkdir(parents=True)
    bench.write_text(f"s\th:m:s\tmax_rss\n{seconds}\t0:00:00\t240\n")
    output = root / "results" / "runs" / folder / "seed1.nc"
    output.parent.mkdir(parents=True)
    with netCDF4.Dataset(output, "w") as ds:
        ds.specimen_particle_count = clumps
        ds.steps = steps


def test_measured_throughput_is_the_median_of_earlier_runs(tmp_path):
    warm = resources.WARM_STARTUP_S
    write_run(tmp_path, "campaign/A/50kPa", 100 + warm, 700, 1e6)  # 7e6 clump-steps/s
    write_run(tmp_path, "campaign/A/100kPa", 200 + warm, 700, 1e6)  # 3.5e6
    write_run(tmp_path, "calibration/k1e8/50kPa", 50 + warm, 100, 1e6)  # 2e6
    write_run(tmp_path, "campaign/B/50kPa", 5, 300, 1e5)  # too short: start-up only
    assert resources.measured_throughput(str(tmp_path), "shear") == pytest.approx(3.5e6)
    assert resources.measured_throughput(str(tmp_path / "none"), "shear") is None


def test_runtime_and_memory_grow_with_the_run_and_the_attempt():
    a, c = SimpleNamespace(gradation="A", sigma="50"), SimpleNamespace(gradation="C", sigma="50")
    first = resources.runtime_minutes(STUDY, "campaign", a, attempt=1, workdir="/nonexistent")
    second = resources.runtime_minutes(STUDY, "campaign", a, attempt=2, workdir="/nonexistent")
    assert second >= 2 * first - 1
    assert resources.runtime_minutes(STUDY, "campaign", c, workdir="/nonexistent") < first
    assert resources.mem_mb(STUDY, "campaign", a) > resources.mem_mb(STUDY, "campaign", c)
    assert resources.mem_mb(STUDY, "campaign", a, attempt=2) > resources.mem_mb(
        STUDY, "campaign", a
    )
    with pytest.raises(
        ValueError, match="unknown job kind 'triaxial'; allowed: specimen, campaign"
    ):
        resources.job_size(STUDY, "triaxial", a)


def write_job(root, kind, output, seconds, clumps, steps):
    """A finished job of ``kind``: its benchmark where its rule writes it, its output with the
    attributes the throughput reads."""
    wildcards = stages.template_wildcards(stages.JOBS[kind][0], output)
    bench = root / stages.job_benchmark(kind).format(**wildcards)
    bench.parent.mkdir(parents=True, exist_ok=True)
    bench.write_text(f"s\th:m:s\tmax_rss\n{seconds}\t0:00:00\t240\n")
    (root / output).parent.mkdir(parents=True, exist_ok=True)
    with netCDF4.Dataset(root / output, "w") as ds:
        if kind in stages.SPECIMEN_JOBS:
            ds.particle_count, ds.generation_steps = clumps, steps
        else:
            ds.specimen_particle_count, ds.steps = clumps, steps


def test_every_kind_of_job_is_paired_with_its_own_output(tmp_path):
    """One job of each kind, at a throughput of its own: the median over the specimen kinds
    and over the run kinds is the middle one, so each was read from the right output."""
    warm = resources.WARM_STARTUP_S
    outputs = {
        "specimen": stages.specimen_path("A", 1),
        "preparation_specimen": stages.PREPARATION_SPECIMEN.format(
            method="deposit", gradation="A", seed=1
        ),
        "density_specimen": stages.DENSITY_SPECIMEN.format(density="1700", seed=1),
        "limit_specimen": stages.LIMIT_SPECIMEN.format(limit="densest", gradation="A", seed=1),
        "campaign": stages.campaign_run_path("A", 50, 1),
        "calibration": stages.calibration_run_path(1e8, 50, 1),
        "preparation_run": stages.PREPARATION_RUN.format(
            method="deposit", gradation="A", sigma="50", seed=1
        ),
        "density_run": stages.DENSITY_RUN.format(density="1700", seed=1),
    }
    rates = {}
    for k, (kind, output) in enumerate(outputs.items()):
        rates[kind] = (k + 1) * 1e6
        write_job(tmp_path, kind, output, 100 + warm, rates[kind] * 100 / 1e6, 1e6)
    specimens = sorted(rates[kind] for kind in stages.SPECIMEN_JOBS)
    runs = sorted(rates[kind] for kind in stages.RUN_JOBS)
    assert resources.measured_throughput(str(tmp_path), "specimen") == pytest.approx(
        (specimens[1] + specimens[2]) / 2
    )
    assert resources.measured_throughput(str(tmp_path), "shear") == pytest.approx(
        (runs[1] + runs[2]) / 2
    )


def test_the_studies_jobs_are_sized_as_the_campaign_jobs_they_resemble():
    sweep = STUDY["preparation_calibration"]
    gradation, density = sweep["gradation"], 1500.0
    denser = copy.deepcopy(STUDY)
    denser["specimen"]["dry_density"] = density
    # a density sweep's specimen: a campaign specimen of the sweep's gradation at its density
    assert resources.job_size(
        STUDY, "density_specimen", SimpleNamespace(density=str(density), seed="1")
    ) == resources.job_size(denser, "specimen", SimpleNamespace(gradation=gradation))
    # a study run shears at contact.stiffness: a campaign run at that stiffness
    at_contact = copy.deepcopy(STUDY)
    at_contact["campaign"]["stiffness"] = STUDY["contact"]["stiffness"]
    w = SimpleNamespace(gradation="B", sigma="50", seed="1", method="deposit")
    assert resources.job_size(STUDY, "preparation_run", w) == resources.job_size(
        at_contact, "campaign", w
    )
    assert resources.job_size(STUDY, "limit_specimen", w) == resources.job_size(
        STUDY, "specimen", w
    )
