"""A full disk: refused before simulating when the folder has no room for the expected
size, and "no space left on device: PATH" with no partial file when a write fails anyway
(netCDF says "HDF error"). The tmpfs cases need root (mount) and are skipped otherwise."""

import errno
import os
import subprocess
from collections import namedtuple

import pytest
import xarray as xr
from fault_helpers import tiny_config_file

from rockshear import runs
from rockshear.cli import main
from rockshear.errors import OutputError
from rockshear.store import io
from rockshear.store.files import write_atomically_with


def _shear(specimen, config, output):
    return main(
        ["shear", str(specimen), "--config", str(config), "--normal-stress-kpa", "50"]
        + ["--stiffness", "1e6", "-o", str(output)]
    )


def test_a_folder_without_room_is_refused_before_simulating(
    tiny_specimen_file, tmp_path, monkeypatch, capsys
):
    config = tiny_config_file(tmp_path / "tiny.yaml")
    stat = namedtuple("statvfs", "f_bavail f_frsize")(10, 4096)
    monkeypatch.setattr(runs.os, "statvfs", lambda folder: stat)
    monkeypatch.setattr(runs, "DirectShearTest", None)  # no simulation may start
    out = tmp_path / "out" / "run.nc"
    assert _shear(tiny_specimen_file, config, out) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no space left on device" in err[0] and "MB free" in err[0]
    assert not out.exists()


def test_a_write_that_meets_a_full_disk_leaves_no_file(tmp_path):
    out = tmp_path / "run.nc"

    def half_then_full(tmp):
        tmp.write_bytes(b"half a file")
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(OutputError, match=f"^no space left on device: {out}$"):
        write_atomically_with(half_then_full, out)
    assert list(tmp_path.iterdir()) == []


def test_other_write_errors_are_not_called_a_full_disk(tmp_path):
    def broken(tmp):
        raise OSError(errno.EIO, "Input/output error")

    with pytest.raises(OSError, match="Input/output error"):
        write_atomically_with(broken, tmp_path / "x.nc")


@pytest.fixture
def small_tmpfs(tmp_path):
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    folder = tmp_path / "full"
    folder.mkdir()
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(folder)], capture_output=True
    )
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs: {done.stderr.decode().strip()}")
    yield folder
    # lazy: a failed netCDF write's handle may live on in a kept traceback
    subprocess.run(["umount", "-l", str(folder)], check=True)


def test_a_netcdf_write_on_a_full_tmpfs(small_tmpfs, tiny_run_file):
    out = small_tmpfs / "run.nc"
    with xr.open_dataset(tiny_run_file) as ds:
        dataset = ds.load()
    with pytest.raises(OutputError, match=f"^no space left on device: {out}$"):
        io.write_atomically(dataset, out)
    assert list(small_tmpfs.iterdir()) == []


def test_the_cli_on_a_small_tmpfs_refuses_before_simulating(
    small_tmpfs, tiny_specimen_file, tmp_path, capsys
):
    config = tiny_config_file(tmp_path / "tiny.yaml")
    assert _shear(tiny_specimen_file, config, small_tmpfs / "run.nc") == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no space left on device" in err[0]
    assert list(small_tmpfs.iterdir()) == []


def test_a_run_that_fills_a_tmpfs_ends_in_one_line(
    small_tmpfs, tiny_specimen_file, tmp_path, monkeypatch, capsys
):
    # past the room check (as if the disk filled during the run): the checkpoints fail and
    # are warned about, then the run file's write fails
    monkeypatch.setattr(runs, "check_free_space", lambda output, needed: None)
    config = tiny_config_file(tmp_path / "tiny.yaml", checkpoint_minutes=0.001)
    out = small_tmpfs / "run.nc"
    assert _shear(tiny_specimen_file, config, out) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == f"rockshear shear: error: no space left on device: {out}"
    assert list(small_tmpfs.iterdir()) == []
