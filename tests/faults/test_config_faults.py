"""Faults in the config: each ends in one ConfigError naming the key (and, through the
workflow, the file), never an IndexError or a silently collapsed run."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from rockshear.cli import main
from rockshear.pipeline.config import ConfigError, validate

ROOT = Path(__file__).resolve().parents[2]


def _error(text):
    with pytest.raises(ConfigError) as caught:
        validate(yaml.safe_load(text))
    return str(caught.value)


def test_numeric_strings_of_snakemakes_loader_become_numbers():
    # yaml.safe_load (Snakemake's loader) reads 1e8 as the string '1e8'
    config = validate(yaml.safe_load("contact: {stiffness: 1e8}\ncampaign: {stiffness: 5e7}"))
    assert config["contact"]["stiffness"] == 1e8
    assert config["campaign"]["stiffness"] == 5e7
    assert validate(yaml.safe_load("test: {layer_count: '4'}"))["test"]["layer_count"] == 4
    # strings stay strings where the schema wants one
    assert validate(yaml.safe_load("campaign: {stiffness: calibrated}"))["campaign"][
        "stiffness"
    ] == ("calibrated")


@pytest.mark.parametrize(
    "text, names",
    [
        ("campaign: {gradations: []}", ["campaign.gradations:", "at least 1"]),
        ("calibration: {stiffnesses: []}", ["calibration.stiffnesses:", "at least 1"]),
        ("test: {normal_stresses_kpa: []}", ["test.normal_stresses_kpa:"]),
        (
            "specimen: {box: {length: 0.1, width: 0.1}}",
            ["specimen.box:", "gradation A", "campaign.gradations", "0.105 m"],
        ),
        ("test: {normal_stresses_kpa: [25, 25.0000001]}", ["test.normal_stresses_kpa:", "25"]),
        ("test: {normal_stresses_kpa: [50, 50]}", ["test.normal_stresses_kpa:", "twice"]),
        ("calibration: {stiffnesses: [1.0e+7, 1.00001e+7]}", ["calibration.stiffnesses:"]),
        ("campaign: {gradations: [A, A]}", ["campaign.gradations:", "twice"]),
        ("test: {normal_stresses_kpa: [25, .inf]}", ["test.normal_stresses_kpa.1:", "finite"]),
        ("contact: {stiffness: .nan}", ["contact.stiffness:", "finite"]),
        ("contact: {stiffness: 'inf'}", ["contact.stiffness:", "finite"]),
    ],
)
def test_bad_values_are_refused_naming_the_key(text, names):
    message = _error(text)
    for name in names:
        assert name in message, message


def test_close_but_distinct_stresses_pass():
    assert validate(yaml.safe_load("test: {normal_stresses_kpa: [25, 25.1]}"))


@pytest.mark.parametrize("option", ["--normal-stress-kpa", "--stiffness"])
@pytest.mark.parametrize("value", ["inf", "nan", "-inf"])
def test_the_cli_refuses_non_finite_numbers(option, value, tmp_path, capsys):
    argv = ["shear", str(tmp_path / "s.nc"), "-o", str(tmp_path / "x.nc")]
    if option == "--stiffness":
        argv += ["--normal-stress-kpa", "50"]
    argv += [f"{option}={value}"]  # -inf would read as an option
    with pytest.raises(SystemExit) as caught:
        main(argv)
    assert caught.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert option in err and value in err


def test_a_gradation_too_large_for_the_box_is_refused_by_the_cli(tmp_path, capsys):
    config = tmp_path / "c.yaml"
    config.write_text(
        "gradations: {T: {d_min: 0.018, d_max: 0.024}}\n"
        "specimen: {box: {length: 0.10, width: 0.10, height: 0.08, wing_length: 0.012}}\n"
        "campaign: {gradations: [T]}\ncalibration: {gradation: T}\ntest: {max_shear_strain: 0.06}\n"
    )
    out = tmp_path / "s.nc"
    assert main(["specimen", "--config", str(config), "--gradation", "C", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "specimen.box" in err[0] and "--gradation" in err[0]
    assert not out.exists()


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("snakemake") is None, reason="snakemake not installed")
@pytest.mark.parametrize(
    "text, expected",
    [
        ("campaign:\n  gradations: []\n", "campaign.gradations"),
        ("test:\n  normal_stresses_kpa: [25, 25.0000001]\n", "test.normal_stresses_kpa"),
    ],
)
def test_workflow_config_errors_name_the_file_given(text, expected, tmp_path):
    config = tmp_path / "mine.yaml"
    config.write_text(text)
    done = subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "--snakefile", str(ROOT / "Snakefile")]
        + ["--directory", str(tmp_path / "wd"), "--configfile", str(config)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode != 0
    output = done.stdout + done.stderr
    assert f"config ({config}): {expected}" in output, output
    assert "IndexError" not in output


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("snakemake") is None, reason="snakemake not installed")
def test_the_workflow_accepts_an_exponent_without_a_point(tmp_path):
    """The file the CLI accepts: stiffness 1e8 is '1e8' for Snakemake's loader."""
    config = tmp_path / "mine.yaml"
    config.write_text((ROOT / "config" / "small.yaml").read_text() + "\n")
    config.write_text(config.read_text().replace("stiffness: 1.0e+6", "stiffness: 1e6"))
    assert "stiffness: 1e6" in config.read_text()
    done = subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "--snakefile", str(ROOT / "Snakefile")]
        + ["--directory", str(tmp_path / "wd"), "--configfile", str(config)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout + done.stderr
