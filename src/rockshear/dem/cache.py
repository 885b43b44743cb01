"""Numba's on-disk cache of the engine, kept consistent with the engine's sources.

Numba's cache of a jitted function embeds the functions it calls but is invalidated only by
changes to its own file: a kernel edited in contact.py would be run stale through the step
loop of engine.py. ``drop_stale_cache`` drops the whole package cache whenever any engine
source changes. The edges that run simulations (runs, bench, the tests) call
``prepare_kernels`` before the first kernel compiles; importing the engine touches nothing
on disk and changes no numba setting.
"""

import hashlib
from pathlib import Path

from .target import tune_for_host

ENGINE_DIR = Path(__file__).resolve().parent


def prepare_kernels():
    """Before the first kernel compiles: the CPU tuning (``target.tune_for_host``), then a
    cache consistent with the sources."""
    tune_for_host()
    drop_stale_cache()


def drop_stale_cache():
    """Delete the cached kernels (``__pycache__/*.nbi, *.nbc``) if any engine source changed
    since the last call; a marker file holds the hash of the sources."""
    digest = hashlib.sha1()
    for path in sorted(ENGINE_DIR.glob("*.py")):
        digest.update(path.read_bytes())
    cache = ENGINE_DIR / "__pycache__"
    marker = cache / "rockshear-engine-sources.sha1"
    try:
        if marker.exists() and marker.read_text() == digest.hexdigest():
            return
        for stale in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
            stale.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        marker.write_text(digest.hexdigest())
    except OSError:
        pass  # read-only install: numba then does not cache either
