"""The code that computes a sweep's numbers, as one hash that every stored chunk records.

``code_hash()`` is a SHA-256 of the kernels' hash (``kernels.version``: every kernel file and
the Numba, llvmlite and NumPy versions, the hash that also names the Numba cache folder), of
the sweep modules a chunk's task runs (:func:`computing_modules`) and of SciPy's version
(the spectral reductions' window and peaks). It is read once per process from the files next to the
imported modules, so a dask worker running another copy of the package reports another
hash. ``sweep.parts`` writes it into the manifest and into each chunk file, a resume of
chunks of other code is refused (``sweep.parts.ChunkStore.open``), and a task whose worker
reports another hash stops the sweep before its result is written (``sweep.engine``).
"""

from __future__ import annotations

import ast
from pathlib import Path

from kernels import KERNELS_HASH, source_hash

FOLDER = Path(__file__).resolve().parent

# The modules whose code decides a chunk's numbers are the task's (``compute``: kernels, then
# reductions) and every sweep module it imports, found from their import statements, so
# that a module the task comes to import is hashed without anyone remembering to list it:
# today ``grid`` (the spec, its points and lines rebuilt from the JSON), ``params`` (scheme
# and forcing codes, defaults), ``reductions`` (spectra), ``floquet`` (multipliers, corrected
# periods), ``verdict`` (regimes), ``variables`` (the stored arrays' shapes and types) and
# ``stability`` (the range check of the squares). Left out, as they change no stored number:
# ``limits`` (grid imports it to refuse work, never to compute), ``warmup`` (how the kernels
# are compiled, not what they compute: the kernels' own hash covers that) and this module. Never
# imported by the task, so never hashed: ``store`` (the client's writer of the finished
# file: one process writes a file, so it cannot mix), ``store_cycle``, ``parts``, ``engine``,
# ``dispatch``, ``scheduler``,
# ``io``, ``errors`` (storage, scheduling, messages), ``simulate``, ``state``, ``point``
# (single runs, never stored as chunks), ``cli`` and its ``cli_*`` modules,
# ``default_sweep``, ``plot``, ``maps_plot`` and its ``maps_*`` modules, ``scenarios``.
TASK = "compute"
NOT_COMPUTING = frozenset({"limits", "code", "warmup"})


def _sweep_imports(path: Path) -> set[str]:
    """The sweep modules a module imports (at its top or in a function)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_bytes(), str(path))):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            parts = node.module.split(".")
            if parts == ["sweep"]:
                found |= {alias.name for alias in node.names}  # from sweep import grid
            elif parts[0] == "sweep":
                found.add(parts[1])
        elif isinstance(node, ast.Import):
            found |= {a.name.split(".")[1] for a in node.names if a.name.startswith("sweep.")}
    return {name for name in found if (path.parent / f"{name}.py").is_file()}


def computing_modules(folder: Path = FOLDER) -> tuple[str, ...]:
    """The sweep modules in ``folder`` whose code decides a chunk's numbers (above)."""
    seen: set[str] = set()
    todo = [TASK]
    while todo:
        name = todo.pop()
        if name not in seen and name not in NOT_COMPUTING:
            seen.add(name)
            todo.extend(_sweep_imports(folder / f"{name}.py"))
    return tuple(sorted(seen))


def _scipy_version() -> str:
    import scipy

    return f"scipy {scipy.__version__}"


def code_hash_of(kernels_hash: str, folder: Path = FOLDER) -> str:
    """The code hash of the kernels of ``kernels_hash`` and the sweep modules in ``folder``."""
    files = [folder / f"{name}.py" for name in computing_modules(folder)]
    return source_hash(files, (f"kernels {kernels_hash}", _scipy_version()))


# the files as this process imports them (an edit made later belongs to the next process)
CODE_HASH = code_hash_of(KERNELS_HASH)


def code_hash() -> str:
    """This process's code hash (module docstring)."""
    return CODE_HASH


def identity() -> dict:
    """What a task reports of the code that ran it: its hash and the folder of its sweep
    package (to name it when it is not the client's)."""
    return {"code_hash": code_hash(), "folder": str(FOLDER)}


def differs(theirs: str | None) -> str:
    """``code X, this code Y`` for a message; an absent hash is the code of a version from
    before chunks recorded theirs."""
    if theirs is None:
        return f"code hash unknown: a version before chunks recorded it; this code {code_hash()}"
    return f"code {theirs}, this code {code_hash()}"
