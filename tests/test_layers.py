"""Each layer imports only what lies below it: analysis, figures, export and store never load
numba, the engine or the protocol; the engine imports nothing else of rockshear."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "rockshear"
ENGINE_FREE = ("analysis", "figures", "export", "store")


def modules_of(folder):
    return [
        f"rockshear.{folder}.{path.stem}" if path.stem != "__init__" else f"rockshear.{folder}"
        for path in sorted((PACKAGE / folder).glob("*.py"))
    ]


@pytest.mark.parametrize("module", [m for folder in ENGINE_FREE for m in modules_of(folder)])
def test_module_loads_neither_numba_nor_engine_nor_protocol(module):
    code = (
        f"import sys, {module}\n"
        "print(sorted(m for m in sys.modules\n"
        "    if m == 'numba' or m.startswith(('numba.', 'rockshear.dem', 'rockshear.protocol'))))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


def _imported_modules(path):
    """Absolute names of the modules a source file imports (relative ones resolved)."""
    package = "rockshear.dem"
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                yield f"{base}.{node.module}" if node.module else base
            else:
                yield node.module


@pytest.mark.parametrize("path", sorted((PACKAGE / "dem").glob("*.py")), ids=lambda p: p.name)
def test_engine_imports_nothing_else_of_rockshear(path):
    outside = [
        name
        for name in _imported_modules(path)
        if name.split(".")[0] == "rockshear" and not name.startswith("rockshear.dem")
    ]
    assert outside == []


def test_importing_the_engine_leaves_its_cache_files_alone(tmp_path):
    """A copy of dem/ with a stale cached kernel: importing it keeps the file (only
    ``drop_stale_cache`` removes it, and only when called)."""
    import shutil

    copy = tmp_path / "rockshear"
    copy.mkdir()
    (copy / "__init__.py").write_text("")
    shutil.copytree(PACKAGE / "dem", copy / "dem", ignore=shutil.ignore_patterns("__pycache__"))
    stale = copy / "dem" / "__pycache__" / "engine.step-1.py311.nbi"
    stale.parent.mkdir()
    stale.write_bytes(b"stale")
    env = {"PYTHONPATH": str(tmp_path), "PYTHONDONTWRITEBYTECODE": "1", "PATH": "/usr/bin:/bin"}

    def python(code):
        result = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, env=env
        )
        assert result.returncode == 0, result.stderr

    python("import rockshear.dem, rockshear.dem.engine, rockshear.dem.cache")
    assert stale.exists()
    python("from rockshear.dem.cache import drop_stale_cache; drop_stale_cache()")
    assert not stale.exists()
