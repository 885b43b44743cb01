"""The workflow tests' fixtures: one finished config/small.yaml campaign per session and
private copies of it."""

import shutil

import pytest
from campaign_helpers import snakemake, write_config


@pytest.fixture(scope="session")
def finished(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("campaign")
    write_config(workdir)
    snakemake(workdir)
    return workdir


@pytest.fixture()
def workdir(finished, tmp_path):
    """A private copy of the finished campaign (tests may change and rerun it)."""
    copy = tmp_path / "copy"
    shutil.copytree(finished, copy, symlinks=True)
    write_config(copy)
    return copy
