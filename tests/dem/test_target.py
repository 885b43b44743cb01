"""The CPU tuning of the kernels: fast gathers only where LLVM prices them out, never over a
user's own numba target, and the same bits either way."""

import os
import subprocess
import sys
from pathlib import Path

import llvmlite.binding as llvm
import pytest

from rockshear.dem import target

HERE = Path(__file__).resolve().parent

# 64 spheres squeezed in a box, whose contacts open, slide and close (the vectorised pair
# loop), and a falling clump gas (the clump passes and the wall contacts)
RUN_SCENE = """
import hashlib, numpy as np
from scenes import clump_gas
from test_pair_loop import _packed_spheres
from rockshear.dem.engine import Simulation
from rockshear.dem import state as S
spheres = _packed_spheres(5)
spheres.run(300)
clumps = Simulation(clump_gas(), gravity=(0.0, 0.0, -500.0))
clumps.run(3000)
digest = hashlib.sha1()
for sim in (spheres, clumps):
    for a in (sim.bodies.position, sim.bodies.velocity, sim.bodies.angular_velocity,
              sim.pairs.shear_force):
        digest.update(np.ascontiguousarray(a).tobytes())
print(int(spheres.counters[S.N_PAIRS]), digest.hexdigest())
"""


def _run_scene(features):
    env = dict(os.environ, NUMBA_CPU_FEATURES=features, PYTHONPATH=str(HERE))
    env.pop("NUMBA_CPU_NAME", None)
    done = subprocess.run(
        [sys.executable, "-c", RUN_SCENE], env=env, capture_output=True, text=True, check=True
    )
    pairs, digest = done.stdout.split()[-2:]
    assert int(pairs) > 50  # the scene exercises the pair loop
    return digest


@pytest.mark.skipif(
    not llvm.get_host_cpu_features().get("avx2", False), reason="needs a CPU with AVX2"
)
def test_fast_gathers_give_the_same_bits():
    plain = llvm.get_host_cpu_features().flatten()
    assert _run_scene(plain) == _run_scene(target.tuned_features())


@pytest.fixture
def clean_numba_env(monkeypatch):
    monkeypatch.delenv("NUMBA_CPU_NAME", raising=False)
    monkeypatch.delenv("NUMBA_CPU_FEATURES", raising=False)
    monkeypatch.setattr(target.numba.core.config, "reload_config", lambda: None)
    return monkeypatch


@pytest.mark.parametrize("host", ["znver1", "znver2", "znver3"])
def test_zen_1_to_3_hosts_compile_with_fast_gathers(clean_numba_env, host):
    clean_numba_env.setattr(target.llvm, "get_host_cpu_name", lambda: host)
    features = target.tune_for_host()
    assert features.endswith(",+fast-gather")
    assert os.environ["NUMBA_CPU_FEATURES"] == features


@pytest.mark.parametrize("host", ["znver4", "skylake", "haswell", "generic"])
def test_other_hosts_keep_numbas_default(clean_numba_env, host):
    clean_numba_env.setattr(target.llvm, "get_host_cpu_name", lambda: host)
    assert target.tune_for_host() is None
    assert "NUMBA_CPU_FEATURES" not in os.environ


@pytest.mark.parametrize("variable", ["NUMBA_CPU_NAME", "NUMBA_CPU_FEATURES"])
def test_a_users_numba_target_is_kept(clean_numba_env, variable):
    clean_numba_env.setattr(target.llvm, "get_host_cpu_name", lambda: "znver3")
    clean_numba_env.setenv(variable, "generic")
    assert target.tune_for_host() is None
    assert os.environ[variable] == "generic"
