"""Numba's on-disk cache across processes: a process that compiles the servo intervals
first, then two that load the step loop from the cache, all run. (A kernel compiled beside
callees loaded from the cache refers to them by name; a later process that loads it must
have loaded them too, which Simulation ensures by loading the step loop first: without,
the third process here died with SIGSEGV.)"""

import os
import subprocess
import sys
import textwrap

import pytest

SERVO_ONLY = textwrap.dedent(
    """
    import math, sys
    import numpy as np
    sys.path.insert(0, {tests!r})
    from rockshear.dem.cache import prepare_kernels
    prepare_kernels()
    from scenes import clump_gas
    from rockshear.dem import servo as SV
    from rockshear.dem.engine import Simulation
    sim = Simulation(clump_gas(seed=5), gravity=(0.0, 0.0, -500.0))
    p = np.zeros(SV.N_PARAMETERS)
    p[SV.WALL], p[SV.TARGET], p[SV.GAIN], p[SV.MAX_VELOCITY] = 1, 1.0e3, 0.5, 0.2
    p[SV.INTERVAL_STEPS], p[SV.INTEGRAL_TIME], p[SV.LENGTH], p[SV.WIDTH] = 1, 0.01, 0.5, 0.5
    p[SV.REFERENCE_WALL], p[SV.REFERENCE_AXIS], p[SV.MIN_CONTACTS] = 4, 1, 1
    p[SV.STOP_TIME] = math.inf
    assert sim.run_servo(p, np.zeros(SV.N_STATE), np.full(3, math.inf), 20) == 20
    """
)
STEPS_ONLY = textwrap.dedent(
    """
    import sys
    sys.path.insert(0, {tests!r})
    from rockshear.dem.cache import prepare_kernels
    prepare_kernels()
    from scenes import clump_gas
    from rockshear.dem.engine import Simulation
    Simulation(clump_gas(seed=5), gravity=(0.0, 0.0, -500.0)).run(20)
    """
)


@pytest.mark.slow  # three processes, the first compiling the step kernels
def test_kernels_cached_by_one_process_run_in_the_next_ones(tmp_path):
    tests = os.path.dirname(os.path.abspath(__file__))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    for name, script in [("servo", SERVO_ONLY), ("steps", STEPS_ONLY), ("steps", STEPS_ONLY)]:
        done = subprocess.run(
            [sys.executable, "-c", script.format(tests=tests)], env=env, capture_output=True
        )
        assert done.returncode == 0, (name, done.returncode, done.stderr.decode()[-2000:])
