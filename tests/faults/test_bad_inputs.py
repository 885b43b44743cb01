"""Unreadable or mismatched specimen files: one line naming the file and what was expected,
exit 2, no traceback (unless --debug), before any simulation."""

import shutil

import pytest

from rockshear.cli import main
from rockshear.errors import InputError
from tiny_campaign import TINY


@pytest.fixture
def tiny_config_file(tmp_path):
    import yaml

    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(TINY))
    return path


def _shear(specimen, output, *extra):
    return main(["shear", str(specimen), "--normal-stress-kpa", "50", "-o", str(output), *extra])


def _one_line(capsys):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert "Traceback" not in err[0]
    return err[0]


def test_a_truncated_specimen_is_named(tiny_specimen_file, tiny_config_file, tmp_path, capsys):
    bad = tmp_path / "truncated.nc"
    bad.write_bytes(tiny_specimen_file.read_bytes()[:20000])
    assert _shear(bad, tmp_path / "run.nc", "--config", str(tiny_config_file)) == 2
    line = _one_line(capsys)
    assert str(bad) in line and "truncated" in line and "rockshear specimen" in line
    assert not (tmp_path / "run.nc").exists()


def test_a_text_file_is_named(tiny_config_file, tmp_path, capsys):
    bad = tmp_path / "notes.nc"
    bad.write_text("gradation: A\n")
    assert _shear(bad, tmp_path / "run.nc", "--config", str(tiny_config_file)) == 2
    line = _one_line(capsys)
    assert str(bad) in line and "not a netCDF file" in line and "rockshear specimen" in line
    assert "backends" not in line


def test_a_run_file_given_as_a_specimen_is_named(tiny_run_file, tiny_config_file, tmp_path, capsys):
    assert _shear(tiny_run_file, tmp_path / "run.nc", "--config", str(tiny_config_file)) == 2
    line = _one_line(capsys)
    assert str(tiny_run_file) in line and "run file" in line and "rockshear specimen" in line
    assert "KeyError" not in line


def test_debug_shows_the_traceback(tmp_path):
    bad = tmp_path / "notes.nc"
    bad.write_text("text")
    with pytest.raises(InputError):
        main(["--debug", "shear", str(bad), "--normal-stress-kpa", "50", "-o", str(tmp_path / "r")])


def test_a_specimen_from_another_box_is_refused(tiny_specimen_file, tmp_path, capsys):
    # made with the tiny 0.10 m box, sheared with the default 0.30 m one (no --config)
    specimen = tmp_path / "T1.nc"
    shutil.copy(tiny_specimen_file, specimen)
    assert _shear(specimen, tmp_path / "run.nc") == 2
    line = _one_line(capsys)
    assert str(specimen) in line and "specimen.box" in line
    assert "0.1 x 0.1 x 0.08 m" in line and "0.3 x 0.3 x 0.2 m" in line
    assert not (tmp_path / "run.nc").exists()
