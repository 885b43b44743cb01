"""Plain helpers of the workflow tests (no tests here): Snakemake on a working directory, dry
runs read as {rule: count}, the small config written with a change."""

import os
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile")]
SIMULATIONS = {"specimen", "calibration_run", "campaign_run"}
AGGREGATIONS = {"aggregate_campaign", "aggregate_calibration"}


# test-only: puts fault_injection/sitecustomize.py in front of every job's interpreter
FAULT_INJECTION = Path(__file__).resolve().parent / "fault_injection"
FAULT_INJECTION_PATH = {
    "PYTHONPATH": os.pathsep.join(
        filter(None, [str(FAULT_INJECTION), os.environ.get("PYTHONPATH")])
    )
}


def simulations_and_aggregations(jobs):
    """The expensive part of a plan (analysis, figures and VTK follow from it)."""
    return {rule: n for rule, n in jobs.items() if rule in SIMULATIONS | AGGREGATIONS}


def snakemake(workdir, *args, env=None, check=True):
    command = [*SNAKEMAKE, "--directory", str(workdir), "--cores", "2", *args]
    result = subprocess.run(command, capture_output=True, text=True, env=env)
    if check and result.returncode != 0:
        raise AssertionError(f"snakemake failed:\n{result.stdout}\n{result.stderr}")
    return result


def planned_jobs(workdir, *args, env=None):
    """{rule: count} of a dry run."""
    out = snakemake(workdir, "-n", "--quiet", "rules", *args, env=env).stdout
    jobs = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit() and parts[0] not in ("total", "job"):
            jobs[parts[0]] = int(parts[1])
    return jobs


def write_config(workdir, change=None):
    config = yaml.safe_load((ROOT / "config" / "small.yaml").read_text())
    if change:
        change(config)
    (workdir / "config").mkdir(exist_ok=True)
    (workdir / "config" / "config.yaml").write_text(yaml.safe_dump(config))
