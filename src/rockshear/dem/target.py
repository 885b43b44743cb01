"""The CPU tuning the engine's kernels are compiled with.

LLVM's cost model for AMD Zen 1-3 (``znver1``-``znver3``) prices AVX2 gathers as slow, so it
leaves the sphere-sphere pair loop scalar on those hosts. Declaring gathers fast (LLVM's
tuning flag ``fast-gather``, which it sets for Intel Skylake and later) keeps the host's
instruction set and scheduling model and lets the loop vectorise (docs/engine.md,
"Vectorised loops"). The flag changes instruction selection, not arithmetic: the kernels use
no fastmath and write their fused multiply-adds out, so a run gives the same bits with and
without it (tests/dem/test_target.py).

Numba reads the target when it first compiles, so ``tune_for_host`` runs before any kernel
does (``rockshear.dem.cache.prepare_kernels``). A user's own ``NUMBA_CPU_NAME`` or
``NUMBA_CPU_FEATURES`` is left as it is.
"""

import os

import llvmlite.binding as llvm
import numba

SLOW_GATHER_HOSTS = ("znver1", "znver2", "znver3")
FAST_GATHER = "+fast-gather"


def host_prices_gathers_out():
    """True on the hosts whose LLVM cost model keeps gathering loops scalar."""
    return llvm.get_host_cpu_name() in SLOW_GATHER_HOSTS


def tuned_features():
    """The host's CPU features with gathers declared fast."""
    return llvm.get_host_cpu_features().flatten() + "," + FAST_GATHER


def tune_for_host():
    """Compile with fast gathers on Zen 1-3 hosts, unless the user chose a numba target.
    Sets ``NUMBA_CPU_FEATURES`` (inherited by child processes) and reloads numba's config;
    returns the features set, or None when nothing changed."""
    if not host_prices_gathers_out():
        return None
    if "NUMBA_CPU_NAME" in os.environ or "NUMBA_CPU_FEATURES" in os.environ:
        return None
    os.environ["NUMBA_CPU_FEATURES"] = tuned_features()
    numba.core.config.reload_config()
    return os.environ["NUMBA_CPU_FEATURES"]
