"""`rockshear workflow [SNAKEMAKE ARGS]`: check the config files first, then run Snakemake.

Snakemake reads ``--configfile`` files before the Snakefile runs, so a YAML syntax error
there reaches the user as "Config file is not valid JSON or YAML", without a line. This
launcher reads the same files (the Snakefile's ``config/config.yaml`` in the working
directory, then every ``--configfile`` in order, each updating the last, as Snakemake merges
them) with the project's loader, reports the first problem as one line with the file, line
and column, validates the merged config against the schema, and only then runs
``python -m snakemake`` with the arguments unchanged.
"""

import subprocess
import sys
from pathlib import Path

import yaml

from .config import ConfigError, read_yaml, validate

BASE_CONFIG = Path("config") / "config.yaml"  # the Snakefile's configfile: directive
CONFIGFILE_OPTIONS = ("--configfile", "--configfiles")
DIRECTORY_OPTIONS = ("--directory", "-d")


def _values_after(args, options):
    """The values of ``options`` in a Snakemake argument list (``--opt a b``, ``--opt=a``)."""
    values, taking = [], False
    for arg in args:
        if taking and not arg.startswith("-"):
            values.append(arg)
            continue
        taking = False
        name, eq, value = arg.partition("=")
        if name in options:
            if eq:
                values.append(value)
            else:
                taking = True
    return values


def config_files(args):
    """The config files Snakemake would read for ``args``, in merge order."""
    directories = _values_after(args, DIRECTORY_OPTIONS)
    workdir = Path(directories[-1]) if directories else Path.cwd()
    base = workdir / BASE_CONFIG
    given = [Path(p) for p in _values_after(args, CONFIGFILE_OPTIONS)]
    return ([base] if base.exists() else []) + given


def read_config_file(path):
    """The mapping in ``path``; a missing file or a YAML error is one ConfigError line."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"--configfile: file not found: {path}")
    try:
        data = read_yaml(path.read_text())
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
        problem = exc.problem or exc.context or "invalid YAML"
        raise ConfigError(f"{where}: not valid YAML: {problem}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        kind = type(data).__name__
        raise ConfigError(f"{path}: the config must be a mapping of keys, not a {kind}")
    return data


def merge(base, update):
    """``update`` over ``base``, mappings merged key by key (Snakemake's update_config)."""
    merged = dict(base)
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def check_config_files(paths):
    """The validated, merged config of ``paths``; a problem names the files."""
    merged = {}
    for path in paths:
        merged = merge(merged, read_config_file(path))
    try:
        return validate(merged)
    except ConfigError as error:
        names = ", ".join(map(str, paths)) or "the defaults"
        raise ConfigError(f"config ({names}): {str(error).removeprefix('config: ')}") from None


def run_workflow(args):
    """Check the config files of ``args``, then run Snakemake with them; its exit code."""
    check_config_files(config_files(args))
    return subprocess.call([sys.executable, "-m", "snakemake", *args])
