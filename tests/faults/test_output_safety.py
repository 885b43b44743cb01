"""Faults at the output: an existing file, the input itself, an unwritable folder. Each ends
in one line and a non-zero exit before any simulation, and the file is left as it was."""

import os

import pytest

from rockshear.cli import main


def _shear(specimen, output, *extra):
    return main(["shear", str(specimen), "--normal-stress-kpa", "50", "-o", str(output), *extra])


def test_an_existing_output_is_refused_without_overwrite(tiny_specimen_file, tmp_path, capsys):
    out = tmp_path / "run.nc"
    out.write_bytes(b"keep me")
    assert _shear(tiny_specimen_file, out) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].endswith(f"{out} exists; pass --overwrite to replace it")
    assert out.read_bytes() == b"keep me"


def test_the_input_as_output_is_refused_even_with_overwrite(tiny_specimen_file, capsys):
    before = tiny_specimen_file.read_bytes()
    assert _shear(tiny_specimen_file, tiny_specimen_file, "--overwrite") == 2
    assert "is the input file" in capsys.readouterr().err
    assert tiny_specimen_file.read_bytes() == before


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes in read-only folders")
def test_an_unwritable_folder_is_refused_before_simulating(tiny_specimen_file, tmp_path, capsys):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        assert _shear(tiny_specimen_file, folder / "run.nc") == 2
    finally:
        folder.chmod(0o700)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot write in" in err[0]


def test_an_existing_specimen_output_is_refused(tmp_path, capsys):
    out = tmp_path / "s.nc"
    out.write_bytes(b"keep me")
    assert main(["specimen", "--gradation", "A", "-o", str(out)]) == 2
    assert "pass --overwrite" in capsys.readouterr().err
    assert out.read_bytes() == b"keep me"
