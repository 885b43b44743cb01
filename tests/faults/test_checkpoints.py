"""Checkpoints: a failed write warns and the run goes on (no temporary file left); writes
are atomic and carry a checksum; a corrupt checkpoint is reported, set aside as
``.corrupt`` and the run starts over, ending as an uninterrupted run."""

import errno
import io

import numpy as np
import pytest
from fault_helpers import assert_same_run

from rockshear.protocol import direct_shear
from rockshear.protocol.direct_shear import (
    CorruptCheckpoint,
    Interrupted,
    _checksum,
    read_checkpoint,
)
from rockshear.runs import run_direct_shear
from tiny_campaign import NORMAL_STRESS_KPA, tiny_config

OFTEN = 1e-4  # minutes: a checkpoint every few chunks


def _run(specimen, output, resume=False, interrupt=None, minutes=OFTEN):
    stream = io.StringIO()
    run_direct_shear(
        tiny_config(checkpoint_minutes=minutes),
        specimen,
        NORMAL_STRESS_KPA,
        1.0e6,
        output,
        resume=resume,
        stream=stream,
        interrupt_after_checkpoints=interrupt,
    )
    return stream.getvalue()


def _interrupted(specimen, output):
    with pytest.raises(Interrupted):
        _run(specimen, output, interrupt=2)
    checkpoint = output.with_name(output.name + ".checkpoint.npz")
    assert checkpoint.exists()
    return checkpoint


def test_a_failed_checkpoint_write_warns_and_the_run_goes_on(
    tiny_specimen_file, tiny_run_file, tmp_path, monkeypatch
):
    def full_disk(file, **arrays):
        file.write(b"PK\x03\x04 half a checkpoint")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(direct_shear, "_save", full_disk)
    out = tmp_path / "run.nc"
    log = _run(tiny_specimen_file, out)
    assert "warning: checkpoint not written (No space left on device" in log
    assert out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]  # no .tmp.npz, no lock
    assert_same_run(out, tiny_run_file)


def test_checkpoints_are_atomic_and_carry_a_checksum(tiny_specimen_file, tmp_path):
    checkpoint = _interrupted(tiny_specimen_file, tmp_path / "run.nc")
    arrays = read_checkpoint(checkpoint)
    with np.load(checkpoint) as npz:
        assert str(npz["checksum"]) == _checksum(arrays)
    assert not list(tmp_path.glob("*.tmp*")) and not list(tmp_path.glob("*.lock"))


def _rewrite_with_a_changed_value(checkpoint):
    """A valid npz whose checksum no longer matches (a bit flipped in a value)."""
    with np.load(checkpoint) as npz:
        arrays = {k: npz[k] for k in npz.files}
    arrays["test.layer"] = arrays["test.layer"] + 1
    np.savez(checkpoint, **arrays)


def _truncate(checkpoint):
    checkpoint.write_bytes(checkpoint.read_bytes()[:1000])


def _garbage_in_the_middle(checkpoint):
    data = bytearray(checkpoint.read_bytes())
    data[len(data) // 2 : len(data) // 2 + 64] = b"\xff" * 64
    checkpoint.write_bytes(bytes(data))


@pytest.mark.parametrize(
    "damage", [_rewrite_with_a_changed_value, _truncate, _garbage_in_the_middle]
)
def test_a_corrupt_checkpoint_is_detected(damage, tiny_specimen_file, tmp_path):
    checkpoint = _interrupted(tiny_specimen_file, tmp_path / "run.nc")
    damage(checkpoint)
    with pytest.raises(CorruptCheckpoint):
        read_checkpoint(checkpoint)


def test_a_corrupt_checkpoint_is_set_aside_and_the_run_starts_over(
    tiny_specimen_file, tiny_run_file, tmp_path
):
    out = tmp_path / "run.nc"
    checkpoint = _interrupted(tiny_specimen_file, out)
    _rewrite_with_a_changed_value(checkpoint)
    log = _run(tiny_specimen_file, out, resume=True, minutes=5.0)
    assert f"warning: checkpoint {checkpoint} is corrupt (checksum mismatch)" in log
    assert "starting from the beginning" in log and "resumed from" not in log
    assert checkpoint.with_name(checkpoint.name + ".corrupt").exists()
    assert not checkpoint.exists()
    assert_same_run(out, tiny_run_file)


def test_a_checkpoint_resumes_bit_for_bit(tiny_specimen_file, tiny_run_file, tmp_path):
    out = tmp_path / "run.nc"
    _interrupted(tiny_specimen_file, out)
    log = _run(tiny_specimen_file, out, resume=True, minutes=5.0)
    assert "resumed from" in log
    assert_same_run(out, tiny_run_file)
