"""One writer per output: ``OUTPUT.lock`` holds its pid; a second writer is refused and
told that pid, a stale lock (its process gone) is taken over with a warning, and the lock
goes at the end, also when the run fails."""

import os
import subprocess
import sys

import pytest
from fault_helpers import tiny_config_file

from rockshear.cli import main
from rockshear.errors import OutputError
from rockshear.runs import OutputLock


def _shear(specimen, config, output, *extra):
    return main(
        ["shear", str(specimen), "--config", str(config), "--normal-stress-kpa", "50"]
        + ["--stiffness", "1e6", "-o", str(output), *extra]
    )


@pytest.fixture
def other_process():
    process = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    yield process.pid
    process.kill()
    process.wait()


def _dead_pid():
    process = subprocess.Popen([sys.executable, "-c", "pass"])
    process.wait()
    return process.pid


def test_a_second_writer_is_refused_and_told_the_pid(
    tiny_specimen_file, tmp_path, other_process, capsys
):
    out = tmp_path / "run.nc"
    lock = tmp_path / "run.nc.lock"
    lock.write_text(f"{other_process}\n")
    config = tiny_config_file(tmp_path / "tiny.yaml")
    assert _shear(tiny_specimen_file, config, out) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"being written by process {other_process}" in err[0]
    assert not out.exists() and lock.read_text() == f"{other_process}\n"


def test_a_stale_lock_is_taken_over_with_a_warning(tiny_specimen_file, tmp_path, capsys):
    out = tmp_path / "run.nc"
    dead = _dead_pid()
    (tmp_path / "run.nc.lock").write_text(f"{dead}\n")
    config = tiny_config_file(tmp_path / "tiny.yaml")
    assert _shear(tiny_specimen_file, config, out) == 0
    assert f"stale lock {tmp_path / 'run.nc.lock'} of process {dead}" in capsys.readouterr().err
    assert out.exists() and not (tmp_path / "run.nc.lock").exists()


def test_the_lock_goes_when_the_run_fails(tiny_specimen_file, tmp_path, capsys):
    out = tmp_path / "run.nc"
    config = tiny_config_file(tmp_path / "tiny.yaml")
    # the tiny run fails the inertial-number gate: --strict makes that an error
    assert _shear(tiny_specimen_file, config, out, "--strict") == 3
    assert not (tmp_path / "run.nc.lock").exists()


def test_the_lock_holds_the_pid_while_held(tmp_path, other_process):
    out = tmp_path / "s.nc"
    with OutputLock(out):
        assert (tmp_path / "s.nc.lock").read_text().split() == [str(os.getpid())]
    assert not (tmp_path / "s.nc.lock").exists()
    (tmp_path / "s.nc.lock").write_text(f"{other_process}\n")
    with pytest.raises(OutputError, match=f"process {other_process}"):
        with OutputLock(out):
            pass


def test_a_specimen_output_is_locked_too(tmp_path, other_process, capsys):
    out = tmp_path / "s.nc"
    (tmp_path / "s.nc.lock").write_text(f"{other_process}\n")
    assert main(["specimen", "--gradation", "A", "-o", str(out)]) == 2
    assert f"process {other_process}" in capsys.readouterr().err
