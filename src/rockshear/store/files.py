"""Writing result files atomically: to a temporary name in the same folder, then a rename,
so that a failed or interrupted job never leaves a half-written file where a finished one
belongs. No engine imports: analysis, figures and VTK use it too."""

import errno
import os
from pathlib import Path

from ..errors import OutputError

# after a failed write, less free space than this means the disk filled up (netCDF reports a
# full disk as "NetCDF: HDF error", not as ENOSPC)
FULL_BELOW = 1024 * 1024


def _disk_full(error, folder):
    if isinstance(error, OSError) and error.errno in (errno.ENOSPC, errno.EDQUOT):
        return True
    try:
        stat = os.statvfs(folder)
    except OSError:
        return False
    return stat.f_bavail * stat.f_frsize < FULL_BELOW


def write_atomically_with(write, path):
    """Call ``write(temporary_path)``, then move the file to ``path``; returns ``path``.
    A full disk raises OutputError "no space left on device: PATH", and no file is left.

    The temporary name keeps the suffix, so writers that pick a format by it (matplotlib)
    still do.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp-{os.getpid()}{path.suffix}")
    try:
        write(tmp)
        os.replace(tmp, path)
    except (OSError, RuntimeError) as error:
        if _disk_full(error, path.parent):
            raise OutputError(f"no space left on device: {path}") from None
        raise
    finally:
        # no partial file: the temporary one goes, whatever stopped the write
        tmp.unlink(missing_ok=True)
    return path


def write_text_atomically(text, path):
    return write_atomically_with(lambda tmp: tmp.write_text(text), path)
