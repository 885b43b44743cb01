"""Shared by every test: the engine's numba cache is made consistent with its sources once,
before any kernel compiles (importing the engine does not do it)."""

from rockshear.dem.cache import drop_stale_cache


def pytest_sessionstart(session):
    drop_stale_cache()
