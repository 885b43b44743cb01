"""Numba's on-disk cache across processes (dem/cache.py).

After a build left unfinished, two jobs that start together: one builds the cache under the
lock, from empty, compiling every kernel, and the other waits and only loads it. A third
process then makes specimens (radius expansion and deposit) and shears one on one and on two
threads without compiling anything. A kernel compiled beside callees loaded from the cache
refers to them by name, and a later process that loads it without them dies with SIGSEGV:
two jobs compiling at once on one cache did, before the lock.
"""

import os
import subprocess
import sys
import textwrap

import pytest

PARTIAL = textwrap.dedent(
    """
    import sys
    sys.path.insert(0, {tests!r})
    from rockshear.dem.cache import drop_stale_cache
    from rockshear.dem.target import tune_for_host
    tune_for_host()
    drop_stale_cache()
    from scenes import clump_gas
    from rockshear.dem.engine import Simulation
    Simulation(clump_gas(seed=5)).run(20)
    """
)
START = textwrap.dedent(
    """
    from rockshear.dem.cache import prepare_kernels
    prepare_kernels()
    """
)
SPECIMENS_AND_RUNS = textwrap.dedent(
    """
    import pathlib, sys
    sys.path.insert(0, {tests!r})
    from rockshear.dem.cache import prepare_kernels
    prepare_kernels()
    from tiny_campaign import tiny_config
    from rockshear.runs import make_specimen, run_direct_shear
    folder = pathlib.Path({folder!r})
    config = tiny_config()
    config["specimen"]["method"] = "deposit"
    make_specimen(config, "T", 2, folder / "deposit.nc")
    config = tiny_config()
    make_specimen(config, "T", 1, folder / "grown.nc")
    for threads in (1, 2):
        config["engine"]["threads"] = threads
        run_direct_shear(config, folder / "grown.nc", 50.0, 1e6, folder / f"run{{threads}}.nc")
    """
)


def _saved(output):
    """Kernels this process compiled and wrote to the cache (NUMBA_DEBUG_CACHE)."""
    return output.count("[cache] data saved")


@pytest.mark.slow  # the first process compiles the engine (about 2-3 min)
def test_one_process_builds_the_cache_and_the_others_only_load_it(tmp_path):
    tests = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # tiny_campaign
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"), NUMBA_DEBUG_CACHE="1")
    # a build left unfinished: some kernels cached, without the lock or the built marker
    partial = subprocess.run(
        [sys.executable, "-c", PARTIAL.format(tests=os.path.join(tests, "dem"))],
        env=env,
        capture_output=True,
        text=True,
    )
    assert partial.returncode == 0 and _saved(partial.stdout) > 10, partial.stderr[-2000:]
    starts = [
        subprocess.Popen(
            [sys.executable, "-c", START],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        for _ in range(2)
    ]
    outputs = [p.communicate()[0] for p in starts]
    assert [p.returncode for p in starts] == [0, 0], [o[-2000:] for o in outputs]
    saved = sorted(_saved(o) for o in outputs)
    assert saved[0] == 0 and saved[1] > 50, saved  # one built it all, the other only loaded
    cached = list((tmp_path / "numba").glob("*/*.nbc"))
    assert saved[1] == len(cached)  # from an empty cache: the unfinished build was dropped
    script = SPECIMENS_AND_RUNS.format(tests=tests, folder=str(tmp_path))
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    compiled = [line for line in done.stdout.splitlines() if "[cache] data saved" in line]
    assert not compiled, compiled  # every kernel they reach was in the build
