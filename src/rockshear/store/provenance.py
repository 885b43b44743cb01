"""Where a result came from: package version, git commit, engine code version."""

import ast
import hashlib
import os
import subprocess
from functools import lru_cache
from importlib import metadata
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


def _without_docstrings(tree):
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                if isinstance(body[0].value.value, str):
                    node.body = body[1:] or [ast.Pass()]
    return tree


def _source_digest(path, skip=()):
    """What the code does: its syntax tree without docstrings (comments are not in it), and
    without the top-level definitions named in ``skip``."""
    tree = _without_docstrings(ast.parse(path.read_text(), filename=str(path)))
    tree.body = [node for node in tree.body if getattr(node, "name", None) not in skip]
    return ast.dump(tree, annotate_fields=False).encode()


def _code_hash(root, folders, data_patterns=(), files=None):
    """A hash of the Python sources of ``folders`` under ``root`` (as syntax trees), of the
    ``files`` {relative path: top-level names left out} and of the bytes of the data files
    matching ``data_patterns``, each under its relative path."""
    digest = hashlib.sha1()
    sources = [(path, ()) for folder in folders for path in sorted((root / folder).glob("*.py"))]
    sources += [(root / name, tuple(skip)) for name, skip in (files or {}).items()]
    for path, skip in sources:
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(_source_digest(path, skip))
    for pattern in data_patterns:
        for path in sorted(root.glob(pattern)):
            digest.update(path.relative_to(root).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


ENGINE_FOLDERS = ("dem", "protocol")
ENGINE_DATA = ("protocol/data/*.yaml",)  # the clump templates
# What writes the specimen and run files, and reads a specimen back for its runs; left out
# are the definitions that cannot change a file's content: reporting, locks, output and
# disk-space checks, and io.py's table and figure writers. A new definition counts unless it
# is added here, so a forgotten one reruns the simulations rather than missing a change.
ENGINE_FILES = {
    "store/io.py": ("write_table", "save_figure"),
    "store/netcdf.py": (),
    "store/specimen.py": (),
    "runs.py": (
        "Progress",
        "_ShearProgress",
        "OutputLock",
        "check_output",
        "check_free_space",
        "expected_run_bytes",
    ),
}
ANALYSIS_FOLDERS = ("analysis", "figures", "export", "store")


def engine_version(package_dir=None):
    """A hash of what a specimen or run depends on: the engine and the test protocol (their
    code, not their docstrings or comments), the protocol's template data and the code that
    writes the specimen and run files (ENGINE_FILES). Changes exactly when the results may.
    ``package_dir``: another copy of the package (tests)."""
    if package_dir is None:
        return _installed_engine_version()
    return _code_hash(Path(package_dir), ENGINE_FOLDERS, ENGINE_DATA, ENGINE_FILES)


# What the bench packing depends on: the engine, the placement, the box and the templates,
# and the bench module that deposits it (not the specimen preparation or the test protocol,
# nor how the bench times and reports the steps it runs on the packing)
PACKING_FILES = {
    "protocol/packing.py": (),
    "protocol/shear_box.py": (),
    "protocol/templates.py": (),
    "bench/benchmark.py": ("run_benchmark", "format_report", "main"),
}


def packing_version(package_dir=None):
    """A hash of the code the bench packing is built with; keys its cache."""
    root = PACKAGE_DIR if package_dir is None else Path(package_dir)
    return _code_hash(root, ("dem",), ENGINE_DATA, PACKING_FILES)


def analysis_version(package_dir=None):
    """A hash of the analysis, figure, export and store code: a change redraws, never
    resimulates."""
    if package_dir is None:
        return _installed_analysis_version()
    return _code_hash(Path(package_dir), ANALYSIS_FOLDERS)


# once per process, and each only where it is asked for: a run needs the engine's version,
# the analysis its own, and hashing a folder's syntax trees takes a tenth of a second or more
@lru_cache(maxsize=1)
def _installed_engine_version():
    return engine_version(PACKAGE_DIR)


@lru_cache(maxsize=1)
def _installed_analysis_version():
    return analysis_version(PACKAGE_DIR)


# the packages whose arithmetic a realisation's bits rest on
NUMERIC_PACKAGES = ("numpy", "numba", "llvmlite")
HOST_KEYS = (
    "host_cpu",
    "numba_cpu_name",
    "numba_cpu_features",
    *(f"{name}_version" for name in NUMERIC_PACKAGES),
)


def host_provenance():
    """The CPU the engine ran on and what numba compiled for, with the numeric packages'
    versions: the specimens are chaotic, and the same config and code have given another
    realisation on another CPU (docs/campaign.md), so a file says where it was made.
    ``numba_cpu_name`` and ``numba_cpu_features`` are "host" unless set (by the user, or by
    rockshear.dem.target on the hosts it tunes for)."""
    import llvmlite.binding as llvm  # loaded already wherever the engine writes a file

    return {
        "host_cpu": llvm.get_host_cpu_name(),
        "numba_cpu_name": os.environ.get("NUMBA_CPU_NAME", "host"),
        "numba_cpu_features": os.environ.get("NUMBA_CPU_FEATURES", "host"),
        **{f"{name}_version": metadata.version(name) for name in NUMERIC_PACKAGES},
    }


def provenance():
    """What a specimen or run file records of its making: versions, commit, host."""
    return {
        "rockshear_version": __version__,
        "git_commit": git_commit(),
        "engine_version": engine_version(),
        **host_provenance(),
    }
