"""Where a result came from: package version, git commit, engine code version."""

import hashlib
import subprocess
from functools import lru_cache
from pathlib import Path

from .. import __version__

PACKAGE_DIR = Path(__file__).resolve().parent.parent


@lru_cache(maxsize=1)
def git_commit():
    """The commit of the checkout the package runs from, or 'unknown' (an installed wheel)."""
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=PACKAGE_DIR,
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip() if out.returncode == 0 else "unknown"


def _code_hash(paths):
    digest = hashlib.sha1()
    for path in paths:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


@lru_cache(maxsize=1)
def engine_version():
    """A hash of the physics code (engine and test protocol): changes when results may."""
    return _code_hash(
        path
        for folder in ("dem", "protocol")
        for path in sorted((PACKAGE_DIR / folder).glob("*.py"))
    )


ANALYSIS_FOLDERS = ("analysis", "figures", "export", "store")


@lru_cache(maxsize=1)
def analysis_version():
    """A hash of the analysis, figure, export and store code: a change redraws, never
    resimulates."""
    return _code_hash(
        path for folder in ANALYSIS_FOLDERS for path in sorted((PACKAGE_DIR / folder).glob("*.py"))
    )


def provenance():
    return {
        "rockshear_version": __version__,
        "git_commit": git_commit(),
        "engine_version": engine_version(),
    }
