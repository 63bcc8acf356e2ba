"""Writing files: atomically (a reader never sees half a file), netCDF4 compressed, with
provenance, and under an OS-level lock (``filelock``) that two writers cannot both hold and
that dies with its process."""

from __future__ import annotations

import os
import signal
import tempfile
import threading
from contextlib import contextmanager
from pathlib import Path

import xarray as xr

from sweep.errors import SweepError


@contextmanager
def atomic_path(path: Path, folder: Path | None = None):
    """A temporary path in ``folder`` (default: beside ``path``; the same file system),
    renamed onto ``path`` when the block ends without error and removed when it raises:
    readers never see half a file."""
    folder = folder or path.parent
    fd, tmp = tempfile.mkstemp(prefix=_temp_prefix(path.name, folder), suffix=".tmp", dir=folder)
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


# what mkstemp adds to the prefix: eight random characters and ".tmp"
TEMP_EXTRA = 8 + len(".tmp")


def _temp_prefix(name: str, folder: Path) -> str:
    """``name.``, cut so that the temporary name fits the file system's NAME_MAX: a legal
    name of 243 to 255 bytes was refused for its temporary suffix alone, as a write failure
    with advice about disk space."""
    room = name_limits(folder)[0] - TEMP_EXTRA
    return os.fsencode(name + ".")[:room].decode(errors="ignore")


def name_limits(folder: Path) -> tuple[int, int]:
    """(NAME_MAX, PATH_MAX) in bytes of the file system of ``folder`` (or of the working
    folder, if that one cannot be asked); Linux's usual 255 and 4096 if neither can."""
    for probe in (folder, Path(".")):
        try:
            return os.pathconf(probe, "PC_NAME_MAX"), os.pathconf(probe, "PC_PATH_MAX")
        except (OSError, ValueError):
            continue
    return 255, 4096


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


def check_writable(
    path: str | Path, name: str = "out", beside: dict[str, str] | None = None, inside: str = ""
) -> Path:
    """Refuse early a path whose folder does not exist or cannot be written, or whose name
    or length the file system cannot take: with each suffix of ``beside`` (what the writer
    puts next to it → what that is: a store's ".parts" folder, its ".lock" file) the name
    must fit NAME_MAX, and the longest path written (its temporary copy, in the folder
    ``path`` + ``inside``) PATH_MAX. Such paths raised OSError from a stat."""
    if not isinstance(path, (str, os.PathLike)) or not str(path):
        raise ValueError(f"{name} must be a file path (str or Path), got {path!r}")
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    _check_lengths(path, name, beside or {}, inside)
    try:
        if not folder.is_dir():
            raise ValueError(f"{name} must be in an existing folder, got {str(path)!r}")
        if not os.access(folder, os.W_OK):
            raise ValueError(f"{name} must be in a writable folder, got {str(path)!r}")
        if path.is_dir():
            raise ValueError(f"{name} must be a file path, got the folder {str(path)!r}")
    except OSError as err:  # a loop of links, say: the path cannot be used either way
        raise ValueError(f"{name} {str(path)!r} cannot be used: {err.strerror or err}") from None
    return path


def shown_path(text: str, keep: int = 120) -> str:
    """A path for a message: a long one as its start and end and its length in bytes."""
    size = len(os.fsencode(text))
    if len(text) <= keep:
        return repr(text)
    return repr(f"{text[: keep // 2]}…{text[-keep // 4 :]}") + f" ({size} bytes)"


def _check_lengths(path: Path, name: str, beside: dict[str, str], inside: str) -> None:
    """ValueError if a name of ``path``, with a suffix of ``beside``, is beyond NAME_MAX or
    the longest path written beyond PATH_MAX (:func:`check_writable`)."""
    name_max, path_max = name_limits(path.parent if str(path.parent) else Path("."))
    for part in path.parent.parts:
        if len(os.fsencode(part)) > name_max:
            raise ValueError(
                f"{name} {shown_path(str(path))}: its folder name {shown_path(part, 40)} is "
                f"beyond this file system's limit of {name_max} bytes a name (NAME_MAX)"
            )
    size = len(os.fsencode(path.name))
    longest = max(("", *beside), key=len)
    if size + len(longest) > name_max:
        also = (
            f" and {size + len(longest)} with the suffix {longest!r} of what is written "
            f"beside it ({beside[longest]})"
            if longest
            else ""
        )
        raise ValueError(
            f"{name} {shown_path(str(path))}: its name is {size} bytes{also}, beyond this "
            f"file system's limit of {name_max} bytes a name (NAME_MAX); use a name of at "
            f"most {name_max - len(longest)} bytes"
        )
    # the longest path written: the longest name beside it, or the temporary copy
    # (atomic_path, its name cut to NAME_MAX) in the folder ``inside`` names, or beside it
    temp_folder = str(path) + inside if inside else str(path.parent)
    temp = len(os.fsencode(temp_folder)) + 1 + min(size + 1 + TEMP_EXTRA, name_max)
    deepest = max(len(os.fsencode(str(path))) + len(longest), temp)
    if deepest >= path_max:  # PATH_MAX counts the terminating NUL
        raise ValueError(
            f"{name} {shown_path(str(path))} is too long: the paths written for it reach "
            f"{deepest} bytes, beyond this system's limit of {path_max - 1} (PATH_MAX); use a "
            "shorter path (a shorter name, or a folder nearer the root)"
        )


@contextmanager
def writing(path, advice=""):
    """An output that cannot be written (disk full, permissions, read-only file system) as
    a SweepError that names the file (a rename's target, where that failed) and ends with
    ``advice`` (a string, or a function called at the failure: what is kept changes while
    the block runs)."""
    try:
        yield
    except SweepError:
        raise  # already says what failed
    except OSError as err:
        where = getattr(err, "filename2", None) or err.filename or path
        text = advice() if callable(advice) else advice
        raise SweepError(f"cannot write {str(where)!r}: {err.strerror or err}.{text}") from None


def open_netcdf(path: Path, unreadable: str) -> xr.Dataset:
    """``xr.open_dataset`` of a file a user named: ValueError ``unreadable (why)`` where it
    cannot be read. netCDF4 is named as the engine: left to guess, xarray answered an empty
    or foreign file with advice to install IO backends."""
    try:
        size = path.stat().st_size
    except OSError as err:
        raise ValueError(f"{unreadable} ({err.strerror or err})") from None
    if size == 0:
        raise ValueError(f"{unreadable} (it is empty: 0 bytes)")
    try:
        return xr.open_dataset(path, engine="netcdf4")
    except Exception as err:  # noqa: BLE001 (a truncated or foreign file raises many types)
        raise ValueError(f"{unreadable} ({type(err).__name__}: {err})") from None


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


@contextmanager
def held_interrupts():
    """Hold a Ctrl-C that arrives during a kernel call until the call has returned.

    Numba hands a NamedTuple back to Python by calling its class, which runs Python code: a
    KeyboardInterrupt raised there, inside Numba's boxing, crashes the process. So, in the
    main thread, SIGINT's handler is swapped for one that only notes the signal, and the
    original handler (the default one raises KeyboardInterrupt) runs once the call is done.
    """
    previous = signal.getsignal(signal.SIGINT)
    if threading.current_thread() is not threading.main_thread() or not callable(previous):
        yield  # no Python handler to defer (signals reach only the main thread)
        return
    caught = []
    signal.signal(signal.SIGINT, lambda signum, frame: caught.append(frame))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if caught:
            previous(signal.SIGINT, caught[0])
