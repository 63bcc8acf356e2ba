"""Writing files: atomically (a reader never sees half a file), netCDF4 compressed, with
provenance, and under an OS-level lock (``filelock``) that two writers cannot both hold and
that dies with its process."""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path

import xarray as xr

from sweep.errors import SweepError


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


def lock_of(store: Path) -> Path:
    return store.with_name(store.name + ".lock")


@contextmanager
def store_lock(store: Path):
    """Hold ``<store>.lock`` for the block, or refuse at once if another process holds it."""
    from filelock import FileLock, Timeout

    path = lock_of(store)
    lock = FileLock(str(path), timeout=0)
    try:
        lock.acquire()
    except Timeout:
        raise SweepError(
            f"store {str(store)!r} is in use by another sweep (its lock {str(path)!r} is held "
            "by a running process); wait for that sweep to end, or choose another store"
        ) from None
    except OSError as err:
        raise SweepError(f"cannot create the lock file {str(path)!r}: {err.strerror}") from None
    try:
        yield
    finally:
        lock.release()


def atomic_write(path: Path, write) -> None:
    """Call ``write(tmp_path)`` then rename onto ``path`` (:func:`atomic_path`)."""
    with atomic_path(path) as tmp:
        write(tmp)


# attributes that change from one run of the same computation to the next (a file's
# identity, as a resumed sweep's bitwise equality, is everything else)
RUN_ATTRIBUTES = ("history", "date_created")


def provenance() -> dict:
    """Attributes that say how a file was made: conventions, this package and the versions
    of what computed and wrote it (ACDD's ``date_created``, UTC)."""
    import platform

    import dask
    import netCDF4
    import numba
    import numpy
    import xarray

    from sweep import __version__

    return {
        "Conventions": "CF-1.11",
        "source": f"beam-slider-sweep {__version__}",
        "python_version": platform.python_version(),
        "numpy_version": numpy.__version__,
        "numba_version": numba.__version__,
        "xarray_version": xarray.__version__,
        "netCDF4_version": netCDF4.__version__,
        "hdf5_version": netCDF4.__hdf5libversion__,
        "dask_version": dask.__version__,
        "date_created": datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
    }


def _short(value: object) -> str:
    """A call argument for ``history``: long sequences summarised, not spelled out."""
    import numpy as np

    if isinstance(value, dict):
        return "{" + ", ".join(f"{k!r}: {_short(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple, np.ndarray)) and len(value) > 8:
        values = np.asarray(value, dtype=float)
        return f"<{values.size} values from {values[0]:g} to {values[-1]:g}>"
    if isinstance(value, np.ndarray):
        return repr(value.tolist())
    return repr(str(value) if isinstance(value, os.PathLike) else value)


def call_text(function: str, arguments: dict) -> str:
    """``function(name=value, …)`` of the arguments given (None ones left out)."""
    given = ", ".join(f"{k}={_short(v)}" for k, v in arguments.items() if v is not None)
    return f"{function}({given})"


def history_line(argv: list[str] | None, api: str = "sweep.run(...)") -> str:
    """A CF ``history`` entry: UTC time and the command (``api``, the call with its
    arguments, when called from Python)."""
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    command = "python -m sweep " + " ".join(argv) if argv is not None else api
    return f"{stamp}: {command}"


def check_writable(path: str | Path, name: str = "out") -> Path:
    """Refuse early a path whose folder does not exist or cannot be written."""
    if not isinstance(path, (str, os.PathLike)) or not str(path):
        raise ValueError(f"{name} must be a file path (str or Path), got {path!r}")
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise ValueError(f"{name} must be in an existing folder, got {str(path)!r}")
    if not os.access(folder, os.W_OK):
        raise ValueError(f"{name} must be in a writable folder, got {str(path)!r}")
    if path.is_dir():
        raise ValueError(f"{name} must be a file path, got the folder {str(path)!r}")
    return path


@contextmanager
def writing(path, advice: str = ""):
    """An output that cannot be written (disk full, permissions, read-only file system) as
    a SweepError that names the file (a rename's target, where that failed) and ends with
    ``advice``."""
    try:
        yield
    except SweepError:
        raise  # already says what failed
    except OSError as err:
        where = getattr(err, "filename2", None) or err.filename or path
        raise SweepError(f"cannot write {str(where)!r}: {err.strerror or err}.{advice}") from None


def write_netcdf(ds: xr.Dataset, path: str | Path) -> Path:
    """Write ``ds`` as netCDF4 with zlib compression through a temporary file + rename."""
    path = Path(path)
    encoding = {
        name: {"zlib": True, "complevel": 4}
        for name, var in ds.variables.items()
        if var.dtype.kind in "fiu" and var.ndim > 0
    }
    for name in ds.coords:  # coordinates have no missing values: no _FillValue
        encoding.setdefault(name, {})["_FillValue"] = None
    atomic_write(
        path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=encoding)
    )
    return path
