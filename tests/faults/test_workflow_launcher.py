"""`rockshear workflow`: config files are checked before Snakemake reads them, so a YAML
syntax error is one line with the file, line and column, and nothing runs."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from rockshear.cli import main
from rockshear.pipeline import launch
from rockshear.pipeline.config import ConfigError

ROOT = Path(__file__).resolve().parents[2]


def test_a_yaml_syntax_error_names_the_file_line_and_column(tmp_path, capsys, monkeypatch):
    bad = tmp_path / "mine.yaml"
    bad.write_text("test:\n  normal_stresses_kpa: [25, 50\n  max_shear_strain: 0.1\n")
    called = []
    monkeypatch.setattr(launch.subprocess, "call", lambda *a, **k: called.append(a) or 0)
    assert main(["workflow", "-n", "--directory", str(tmp_path), "--configfile", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert f"{bad}:3:" in err[0] and "not valid YAML" in err[0]
    assert not called  # Snakemake never started


def test_a_bad_value_names_every_file_merged(tmp_path, capsys, monkeypatch):
    (tmp_path / "config").mkdir()
    base = tmp_path / "config" / "config.yaml"
    base.write_text((ROOT / "config" / "small.yaml").read_text())
    mine = tmp_path / "mine.yaml"
    mine.write_text("test:\n  normal_stresses_kpa: [25, 25.0000001]\n")
    monkeypatch.setattr(launch.subprocess, "call", lambda *a, **k: 0)
    assert main(["workflow", "-d", str(tmp_path), "--configfile", str(mine)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"config ({base}, {mine}): test.normal_stresses_kpa" in err[0]


def test_configfiles_are_merged_in_order_over_the_snakefiles_own(tmp_path):
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "config.yaml").write_text("test: {shear_velocity: 0.05}\n")
    first, second = tmp_path / "a.yaml", tmp_path / "b.yaml"
    first.write_text("test: {max_shear_strain: 0.06, shear_velocity: 0.02}\n")
    second.write_text("test: {max_shear_strain: 0.08}\n")
    args = ["--cores", "2", "--directory", str(tmp_path), "--configfile", str(first), str(second)]
    files = launch.config_files(args)
    assert files == [tmp_path / "config" / "config.yaml", first, second]
    config = launch.check_config_files(files)
    assert config["test"]["max_shear_strain"] == 0.08
    assert config["test"]["shear_velocity"] == 0.02
    assert config["test"]["normal_stresses_kpa"]  # the defaults fill the rest
    elsewhere = ["--directory", str(tmp_path / "elsewhere")]  # no config/config.yaml there
    assert launch.config_files([*elsewhere, f"--configfile={first}", "-n"]) == [first]


def test_a_missing_or_non_mapping_file_is_one_line(tmp_path):
    with pytest.raises(ConfigError, match="file not found"):
        launch.read_config_file(tmp_path / "absent.yaml")
    listed = tmp_path / "list.yaml"
    listed.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="must be a mapping"):
        launch.read_config_file(listed)


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("snakemake") is None, reason="snakemake not installed")
def test_a_good_config_reaches_snakemake_with_the_arguments_unchanged(tmp_path):
    (tmp_path / "config").mkdir()
    shutil.copy(ROOT / "config" / "small.yaml", tmp_path / "config" / "config.yaml")
    done = subprocess.run(
        [sys.executable, "-m", "rockshear", "workflow", "-n", "--quiet", "rules"]
        + ["--snakefile", str(ROOT / "Snakefile"), "--directory", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "campaign_run" in done.stdout + done.stderr
