"""Writing netCDF4 files: compressed, and atomically (a reader never sees half a file)."""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path

import xarray as xr


@contextmanager
def atomic_path(path: Path, folder: Path | None = None):
    """A temporary path in ``folder`` (default: beside ``path``; the same file system),
    renamed onto ``path`` when the block ends without error and removed when it raises:
    readers never see half a file."""
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=folder or path.parent)
    os.close(fd)
    try:
        yield tmp
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would hide the file from others
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def atomic_write(path: Path, write) -> None:
    """Call ``write(tmp_path)`` then rename onto ``path`` (:func:`atomic_path`)."""
    with atomic_path(path) as tmp:
        write(tmp)


def history_line(argv: list[str] | None, api: str = "sweep.run(...)") -> str:
    """A CF ``history`` entry: UTC time and the command (``api`` when called from Python)."""
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    command = "python -m sweep " + " ".join(argv) if argv is not None else api
    return f"{stamp}: {command}"


def check_writable(path: str | Path, name: str = "out") -> Path:
    """Refuse early a path whose folder does not exist or cannot be written."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise ValueError(f"{name} must be in an existing folder, got {str(path)!r}")
    if not os.access(folder, os.W_OK):
        raise ValueError(f"{name} must be in a writable folder, got {str(path)!r}")
    if path.is_dir():
        raise ValueError(f"{name} must be a file path, got the folder {str(path)!r}")
    return path


def write_netcdf(ds: xr.Dataset, path: str | Path) -> Path:
    """Write ``ds`` as netCDF4 with zlib compression through a temporary file + rename."""
    path = Path(path)
    encoding = {
        name: {"zlib": True, "complevel": 4}
        for name, var in ds.variables.items()
        if var.dtype.kind in "fiu" and var.ndim > 0
    }
    atomic_write(
        path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=encoding)
    )
    return path
