"""kill -9 in the middle of shearing, then --resume: the run file equals an uninterrupted
run's bit for bit (SIGKILL: no handler runs, the checkpoint on disk is all there is; the
lock left behind is stale and taken over)."""

import signal
import subprocess
import sys
import time

import pytest
from fault_helpers import assert_same_run, tiny_config_file


def _command(specimen, config, output, *extra):
    return [
        sys.executable,
        "-m",
        "rockshear.cli",
        "shear",
        str(specimen),
        "--config",
        str(config),
        "--normal-stress-kpa",
        "50",
        "--stiffness",
        "1e6",
        "-o",
        str(output),
        *extra,
    ]


@pytest.mark.slow
def test_sigkill_then_resume_is_bit_identical(tiny_specimen_file, tiny_run_file, tmp_path):
    config = tiny_config_file(tmp_path / "tiny.yaml", checkpoint_minutes=0.002)
    out = tmp_path / "run.nc"
    checkpoint = tmp_path / "run.nc.checkpoint.npz"
    process = subprocess.Popen(
        _command(tiny_specimen_file, config, out), stderr=subprocess.PIPE, text=True
    )
    deadline = time.monotonic() + 300
    while not checkpoint.exists() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    process.send_signal(signal.SIGKILL)
    process.wait()
    process.stderr.close()
    assert process.returncode == -signal.SIGKILL, "the run ended before its first checkpoint"
    assert checkpoint.exists() and not out.exists()
    assert (tmp_path / "run.nc.lock").exists()  # nothing cleans up after SIGKILL

    done = subprocess.run(
        _command(tiny_specimen_file, config, out, "--resume"),
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    assert "resumed from" in done.stderr
    assert "stale lock" in done.stderr
    assert not checkpoint.exists() and not (tmp_path / "run.nc.lock").exists()
    assert_same_run(out, tiny_run_file)
