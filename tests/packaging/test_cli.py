"""The command line a user meets: --version, python -m rockshear, a help text for every
option, and -q / -v through the "rockshear" logger."""

import argparse
import logging
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import yaml

from rockshear import __version__
from rockshear.cli import build_parser, configure_logging, main
from tiny_campaign import TINY

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def restore_logging():
    logger = logging.getLogger("rockshear")
    level = logger.level
    yield
    logger.setLevel(level)


def test_version_prints_the_package_version(capsys):
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert __version__ == version
    assert capsys.readouterr().out.strip() == f"rockshear {version}"


def test_python_dash_m_rockshear_runs_the_cli():
    done = subprocess.run(
        [sys.executable, "-m", "rockshear", "--help"], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    assert "usage: rockshear" in done.stdout and "shear" in done.stdout
    done = subprocess.run(
        [sys.executable, "-m", "rockshear", "--version"], capture_output=True, text=True
    )
    assert done.returncode == 0 and done.stdout.strip() == f"rockshear {__version__}"


def _parsers():
    """The top-level parser and every subcommand's, by name."""
    parser = build_parser()
    found = {"rockshear": parser}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            found.update({f"rockshear {n}": p for n, p in action.choices.items()})
    return found


def test_every_option_of_every_subcommand_has_a_help_text():
    parsers = _parsers()
    assert {"rockshear shear", "rockshear specimen", "rockshear bench"} <= set(parsers)
    missing = [
        f"{name} {action.option_strings or action.dest}"
        for name, parser in parsers.items()
        for action in parser._actions
        if not isinstance(action, argparse._SubParsersAction)
        and not (action.help and action.help.strip() and action.help != argparse.SUPPRESS)
    ]
    assert missing == []


def _specimen(tmp_path, *flags):
    config = tmp_path / "tiny.yaml"
    config.write_text(yaml.safe_dump(TINY))
    out = tmp_path / f"specimen{len(flags)}.nc"
    command = [*flags, "specimen", "--config", str(config), "--gradation", "T", "-o", str(out)]
    return main(command)


def test_quiet_silences_the_progress_lines(tmp_path, capsys, restore_logging):
    assert _specimen(tmp_path) == 0
    shown = capsys.readouterr().err
    assert "specimen T seed 1: " in shown and "wrote" in shown
    assert _specimen(tmp_path, "-q") == 0
    assert capsys.readouterr().err == ""


def test_verbose_and_quiet_set_the_rockshear_logger(restore_logging):
    logger = logging.getLogger("rockshear")
    parser = build_parser()
    for flags, level in (([], logging.INFO), (["-v"], logging.DEBUG), (["-q"], logging.WARNING)):
        args = parser.parse_args([*flags, "makespan", "benchmarks"])
        configure_logging(args.verbose, args.quiet)
        assert logger.level == level
        assert logging.getLogger("rockshear.runs").getEffectiveLevel() == level
    with pytest.raises(SystemExit):
        parser.parse_args(["-v", "-q", "makespan", "benchmarks"])
