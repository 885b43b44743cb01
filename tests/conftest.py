"""Shared by every test: the engine's numba cache made consistent with its sources once,
before any kernel compiles (importing the engine does not do it), and the tiny specimen and
run of tiny_campaign.py, computed once per session."""

import pytest

from rockshear.dem.cache import prepare_kernels
from tiny_campaign import NORMAL_STRESS_KPA, tiny_config


def pytest_sessionstart(session):
    prepare_kernels()


@pytest.fixture(scope="session")
def tiny_specimen_file(tmp_path_factory):
    from rockshear.runs import make_specimen

    path = tmp_path_factory.mktemp("specimen") / "T1.nc"
    make_specimen(tiny_config(), "T", 1, path)
    return path


@pytest.fixture(scope="session")
def tiny_run_file(tiny_specimen_file, tmp_path_factory):
    from rockshear.runs import run_direct_shear

    path = tmp_path_factory.mktemp("run") / "T1_50kPa.nc"
    run_direct_shear(tiny_config(), tiny_specimen_file, NORMAL_STRESS_KPA, 1.0e6, path)
    return path
