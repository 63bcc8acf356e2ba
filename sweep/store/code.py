"""The code that computes a sweep's numbers, as one hash that every stored chunk records.

``code_hash()`` is a SHA-256 of the kernels' hash (``kernels.version``: every file of the
kernels' wings and the Numba, llvmlite and NumPy versions, the hash that also names the
Numba cache folder), of every file of the sweep package, in every wing, found by walking its
folder (``kernels.version.source_files``: a file added or moved is hashed without being
listed anywhere), and of SciPy's version (the spectral reductions' window). So any edit to
the package makes another code: a figure's or a message's too, which changes no stored
number, is refused as another code's chunks rather than risk one that does. It is read
once per process from the files next to the imported modules, so a dask worker running
another copy of the package reports another hash. ``sweep.store.parts`` writes it into the
manifest and into each chunk file, a resume of chunks of other code is refused
(``ChunkStore.open``), and a task whose worker reports another hash stops the sweep before
its result is written (``sweep.engine.dispatch``).
"""

from __future__ import annotations

from pathlib import Path

from kernels import KERNELS_HASH, source_files, source_hash

# the sweep package's folder (this file is in its store wing)
PACKAGE_FOLDER = Path(__file__).resolve().parents[1]


def _scipy_version() -> str:
    import scipy

    return f"scipy {scipy.__version__}"


def code_hash_of(kernels_hash: str, folder: Path = PACKAGE_FOLDER) -> str:
    """The code hash of the kernels of ``kernels_hash`` and the sweep package in ``folder``."""
    versions = (f"kernels {kernels_hash}", _scipy_version())
    return source_hash(source_files(folder), versions, root=folder.parent)


# the files as this process imports them (an edit made later belongs to the next process)
CODE_HASH = code_hash_of(KERNELS_HASH)


def code_hash() -> str:
    """This process's code hash (module docstring)."""
    return CODE_HASH


def identity() -> dict:
    """What a task reports of the code that ran it: its hash and the folder of its sweep
    package (to name it when it is not the client's)."""
    return {"code_hash": code_hash(), "folder": str(PACKAGE_FOLDER)}


def differs(theirs: str | None) -> str:
    """``code X, this code Y`` for a message; an absent hash is the code of a version from
    before chunks recorded theirs."""
    if theirs is None:
        return f"code hash unknown: a version before chunks recorded it; this code {code_hash()}"
    return f"code {theirs}, this code {code_hash()}"
