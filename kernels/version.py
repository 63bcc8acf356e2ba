"""The kernels' code as one hash, and the Numba cache folder that it keys.

Numba's on-disk cache checks only a compiled function's own file (its modification time and
size): a kernel that calls or inlines one from another file (``hht`` calling ``banded``,
``block`` reading ``layout``'s offsets, every kernel ``status``'s codes) is loaded stale after
that other file is edited. So the cache folder is named by a SHA-256 of every file of the
package, in every wing (``source_files``: found by walking the folder, so a file added or
moved is hashed without anyone listing it; its path inside the package is hashed with its
bytes, so a move is a change too), and of the Numba, llvmlite and NumPy versions that
compile them; each version of the kernels then compiles into a folder of its own and can
never load another's functions. ``kernels/jit.py`` points ``numba.config.CACHE_DIR`` there
before any kernel is decorated, since Numba reads it then.

The hash is read once per process, when the package is imported, from the files next to
this module: a process (a dask worker) running another copy of the package gets another
hash. ``sweep.store.code`` extends it with every file of the sweep package into the hash
that each stored chunk records.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import warnings
from collections.abc import Iterable
from pathlib import Path

FOLDER = Path(__file__).resolve().parent
HASH_LENGTH = 16  # hex digits, as the spec hash's (``sweep.spec.grid.SweepSpec.hash``)
APP = "beam-slider"


def source_files(folder: Path) -> list[Path]:
    """Every Python file of the package in ``folder``, in every subfolder (wing), by path."""
    return sorted(folder.rglob("*.py"), key=lambda p: p.relative_to(folder).as_posix())


def source_hash(
    files: Iterable[Path], versions: Iterable[str] = (), root: Path | None = None
) -> str:
    """SHA-256 (first HASH_LENGTH hex digits) of files' names (their paths below ``root``,
    or their own names) and bytes, and of version strings; each field carries its length,
    so no two different inputs run together."""
    digest = hashlib.sha256()
    for path in files:
        data = path.read_bytes()
        name = path.relative_to(root).as_posix() if root is not None else path.name
        digest.update(f"{name}\0{len(data)}\0".encode())
        digest.update(data)
    for text in versions:
        digest.update(f"{len(text)}\0{text}".encode())
    return digest.hexdigest()[:HASH_LENGTH]


def compiler_versions() -> tuple[str, ...]:
    import llvmlite
    import numba
    import numpy

    return (
        f"numba {numba.__version__}",
        f"llvmlite {llvmlite.__version__}",
        f"numpy {numpy.__version__}",
    )


def kernels_hash(folder: Path = FOLDER) -> str:
    """The hash of the kernel files in ``folder`` (``source_files``) and of the compilers."""
    return source_hash(source_files(folder), compiler_versions(), root=folder.parent)


# the files as this process imports them (an edit made later belongs to the next process)
KERNELS_HASH = kernels_hash()


def _private_folder(path: Path) -> bool:
    """A folder only this user can write: compiled functions are loaded (unpickled) from the
    cache, so a shared temporary folder must not be one another user could have planted."""
    if not hasattr(os, "getuid"):
        return True
    info = path.stat()
    return info.st_uid == os.getuid() and not info.st_mode & 0o022


def _usable(folder: Path, private: bool = False) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True, mode=0o700)
        if private and not _private_folder(folder.parents[1]):
            return False
        tempfile.TemporaryFile(dir=folder).close()  # what Numba itself tries
    except OSError:
        return False
    return True


def default_base(environ=os.environ) -> Path:
    """The per-user cache folder of this package's compiled kernels: under
    ``$XDG_CACHE_HOME`` (if absolute) or ``~/.cache``."""
    xdg = environ.get("XDG_CACHE_HOME", "")
    root = Path(xdg) if os.path.isabs(xdg) else Path.home() / ".cache"
    return root / APP / "numba"


def cache_dir(code: str = KERNELS_HASH, base: str | None = None) -> Path | None:
    """The folder this version of the kernels compiles into: ``<base>/<hash>``, ``base``
    being the user's ``NUMBA_CACHE_DIR`` (Numba's ``config.CACHE_DIR``) if set, else
    :func:`default_base`; if that cannot be written, a private folder in the temporary
    folder; None (with a warning) if neither can be."""
    chosen = Path(os.path.abspath(base)) / code if base else default_base() / code
    if _usable(chosen):
        return chosen
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    fallback = Path(tempfile.gettempdir()) / f"{APP}-{uid}" / "numba" / code
    if _usable(fallback, private=True):
        warnings.warn(
            f"cannot write the Numba cache folder {str(chosen)!r}; compiling the kernels into "
            f"{str(fallback)!r} instead (set NUMBA_CACHE_DIR to a writable folder to choose)",
            RuntimeWarning,
            stacklevel=2,
        )
        return fallback
    warnings.warn(
        f"cannot write the Numba cache folder {str(chosen)!r} nor {str(fallback)!r}: the "
        "kernels use Numba's own cache beside their files, which may load stale functions "
        "after a kernel edit; set NUMBA_CACHE_DIR to a writable folder",
        RuntimeWarning,
        stacklevel=2,
    )
    return None


def use_keyed_cache() -> Path | None:
    """Point Numba's cache at :func:`cache_dir` (called by ``kernels/jit.py`` before
    any kernel is decorated); returns the folder. A base that already ends in this hash (the
    package imported again in one process) is kept as it is."""
    import numba

    base = numba.config.CACHE_DIR or None
    if base and Path(base).name == KERNELS_HASH:
        return Path(base)
    folder = cache_dir(KERNELS_HASH, base)
    if folder is not None:
        numba.config.CACHE_DIR = str(folder)
    return folder
