"""Writing result files atomically: to a temporary name in the same folder, then a rename,
so that a failed or interrupted job never leaves a half-written file where a finished one
belongs. No engine imports: analysis, figures and VTK use it too."""

import os
from pathlib import Path


def write_atomically_with(write, path):
    """Call ``write(temporary_path)``, then move the file to ``path``; returns ``path``.

    The temporary name keeps the suffix, so writers that pick a format by it (matplotlib)
    still do.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp-{os.getpid()}{path.suffix}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def write_text_atomically(text, path):
    return write_atomically_with(lambda tmp: tmp.write_text(text), path)
