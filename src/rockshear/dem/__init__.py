"""The DEM engine: rigid clumps of spheres, planar walls, the linear contact model."""

import hashlib
from pathlib import Path


def _drop_stale_numba_cache():
    """Numba's on-disk cache of a jitted function embeds the functions it calls but is
    invalidated only by changes to its own file: a kernel edited in contact.py would be
    run stale through the step loop of engine.py. So the whole package cache is dropped
    whenever any engine source changes."""
    here = Path(__file__).resolve().parent
    digest = hashlib.sha1()
    for path in sorted(here.glob("*.py")):
        digest.update(path.read_bytes())
    cache = here / "__pycache__"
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


_drop_stale_numba_cache()
