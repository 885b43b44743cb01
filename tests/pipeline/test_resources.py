"""Cluster resources follow the size of a run: particle count, steps, measured throughput."""

from pathlib import Path
from types import SimpleNamespace

import netCDF4
import pytest

from rockshear.pipeline import resources
from rockshear.pipeline.config import load_config

STUDY = load_config(Path(__file__).resolve().parents[1] / "config" / "config.yaml")


@pytest.mark.parametrize("gradation, generated", [("A", 717), ("B", 308), ("C", 157)])
def test_particle_count_estimate_matches_the_generated_specimens(gradation, generated):
    # generated: clumps in the full campaign's specimens (results/tables/table1_gradations.csv)
    assert resources.particle_count(STUDY, gradation) == pytest.approx(generated, rel=0.15)


def test_time_step_estimate_matches_the_engine_step_of_gradation_a():
    # the engine's automatic step for gradation A at kn = 1e8 (rockshear bench): 2.26e-6 s
    assert resources.time_step(STUDY, "A", 1e8) == pytest.approx(2.26e-6, rel=0.05)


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
    a, c = SimpleNamespace(gradation="A"), SimpleNamespace(gradation="C")
    first = resources.runtime_minutes(STUDY, "campaign", a, attempt=1, workdir="/nonexistent")
    second = resources.runtime_minutes(STUDY, "campaign", a, attempt=2, workdir="/nonexistent")
    assert second >= 2 * first - 1
    assert resources.runtime_minutes(STUDY, "campaign", c, workdir="/nonexistent") < first
    assert resources.mem_mb(STUDY, "campaign", a) > resources.mem_mb(STUDY, "campaign", c)
    assert resources.mem_mb(STUDY, "campaign", a, attempt=2) > resources.mem_mb(
        STUDY, "campaign", a
    )
    with pytest.raises(ValueError, match="allowed: specimen, campaign, calibration"):
        resources.job_size(STUDY, "triaxial", a)
