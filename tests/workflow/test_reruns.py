"""The workflow reruns exactly what a change touches (real run of config/small.yaml).

A copy of the small config is run once in a temporary working directory; each test then asks
Snakemake (dry run) what a change would rerun, or really reruns a little.
"""

import os
import signal
import subprocess
import time

import pytest
import xarray as xr
import yaml
from campaign_helpers import (
    FAULT_INJECTION_PATH,
    ROOT,
    SIMULATIONS,
    SNAKEMAKE,
    planned_jobs,
    simulations_and_aggregations,
    snakemake,
    write_config,
)

pytestmark = pytest.mark.slow  # a real small campaign, then dry runs and small reruns


def test_a_finished_campaign_has_nothing_left_to_do(workdir):
    assert planned_jobs(workdir) == {}


def test_changing_an_analysis_or_figure_option_reruns_no_simulation(workdir):
    def change(config):
        config["analysis"] = {"smoothing_records": 9}
        config["figures"] = {"dpi": 300}

    write_config(workdir, change)
    jobs = planned_jobs(workdir)
    assert SIMULATIONS.isdisjoint(jobs)
    assert {"strength", "dilation", "calibration_choice", "fig03_stress_strain"} <= set(jobs)
    assert jobs["fig15_force_chains"] == 1  # the dpi is a figure option


def test_changing_gradation_b_reruns_only_b_and_the_aggregation(workdir):
    def change(config):
        config["gradations"]["B"]["d_max"] = 0.027

    write_config(workdir, change)
    jobs = planned_jobs(workdir)
    expensive = simulations_and_aggregations(jobs)
    assert expensive == {"specimen": 1, "campaign_run": 2, "aggregate_campaign": 1}
    assert jobs["export_vtk"] == 2 and "calibration_choice" not in jobs
    out = snakemake(workdir, "-n").stdout
    assert "output: results/specimens/B/seed1.nc" in out
    assert "output: results/specimens/A/seed1.nc" not in out


def test_deleting_one_run_reruns_only_that_run_and_what_follows(workdir):
    (workdir / "results/runs/campaign/B/25kPa/seed1.nc").unlink()
    jobs = planned_jobs(workdir)
    assert simulations_and_aggregations(jobs) == {"campaign_run": 1, "aggregate_campaign": 1}
    assert jobs["export_vtk"] == 1


def test_a_run_shared_with_the_calibration_is_made_once_for_both(workdir):
    # small.yaml calibrates on A and its sweep holds the campaign's stiffness
    (workdir / "results/runs/campaign/A/25kPa/seed1.nc").unlink()
    jobs = planned_jobs(workdir)
    assert simulations_and_aggregations(jobs) == {
        "campaign_run": 1,
        "aggregate_campaign": 1,
        "aggregate_calibration": 1,
    }


def test_keep_going_one_failing_run_keeps_the_others(workdir):
    for sigma in (25, 50):
        (workdir / f"results/runs/campaign/B/{sigma}kPa/seed1.nc").unlink()
    kept = workdir / "results/runs/campaign/A/50kPa/seed1.nc"
    before = kept.stat().st_mtime
    env = {**os.environ, "ROCKSHEAR_INJECT_FAILURE": "campaign/B/25kPa", **FAULT_INJECTION_PATH}
    result = snakemake(workdir, "--keep-going", env=env, check=False)
    assert result.returncode != 0
    assert not (workdir / "results/runs/campaign/B/25kPa/seed1.nc").exists()
    assert (workdir / "results/runs/campaign/B/50kPa/seed1.nc").exists()  # the other ran
    assert kept.stat().st_mtime == before  # finished results are untouched
    assert "injected failure" in (workdir / "logs/campaign/B/25kPa/seed1.log").read_text()
    # the next invocation reruns only the failed run and what follows from it
    jobs = planned_jobs(workdir)
    assert simulations_and_aggregations(jobs) == {"campaign_run": 1, "aggregate_campaign": 1}


def test_a_calibrated_campaign_waits_for_the_calibrations_choice(workdir):
    def change(config):
        config["campaign"]["stiffness"] = "calibrated"

    write_config(workdir, change)
    (workdir / "results/calibration/selected.yaml").unlink()
    jobs = planned_jobs(workdir)
    assert jobs["calibration_choice"] == 1 and jobs["campaign_run"] == 4
    # the sweep's runs at 1e6 were the campaign's; a calibrated campaign shares none
    assert jobs["calibration_run"] == 2
    run = "results/runs/campaign/A/25kPa/seed1.nc"
    snakemake(workdir, run)
    chosen = yaml.safe_load((workdir / "results/calibration/selected.yaml").read_text())
    with xr.open_dataset(workdir / run) as ds:
        assert ds.attrs["particle_stiffness"] == chosen["stiffness"]


def test_a_killed_run_resumes_from_its_checkpoint(workdir):
    def change(config):
        config["test"]["checkpoint_minutes"] = 1e-9  # checkpoint at every servo interval
        config["test"]["max_shear_strain"] = 0.12  # the longest the wings allow

    write_config(workdir, change)
    target = "results/runs/campaign/A/50kPa/seed1.nc"
    checkpoint = workdir / (target + ".checkpoint.npz")
    command = [*SNAKEMAKE, "--directory", str(workdir), "--cores", "1", target]
    process = subprocess.Popen(
        command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    deadline = time.monotonic() + 120
    while not checkpoint.exists() and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.05)
    time.sleep(0.2)  # a few more checkpoints, well before the end of the run
    os.killpg(process.pid, signal.SIGTERM)  # as a scheduler or Ctrl-C would
    process.wait(timeout=60)
    assert checkpoint.exists() and not (workdir / target).exists()
    snakemake(workdir, target)
    assert (workdir / target).exists() and not checkpoint.exists()
    assert "resumed from" in (workdir / "logs/campaign/A/50kPa/seed1.log").read_text()


def test_laboratory_curves_rerun_the_analysis_only_and_appear_in_the_tables(workdir):
    def change(config):
        config["analysis"] = {"lab_curves": str(ROOT / "resources/lab/example_curves.csv")}

    write_config(workdir, change)
    assert SIMULATIONS.isdisjoint(planned_jobs(workdir))
    snakemake(workdir, "analysis", "figures")
    fits = (workdir / "results/tables/envelope_fits.csv").read_text()
    assert "laboratory (measured)" in fits and "laboratory (fitted)" in fits
