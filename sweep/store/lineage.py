"""Where a file comes from: its provenance (package version, git revision, date), the
history line of the call or command that wrote it, and the source of a run's state."""

from __future__ import annotations

import os
from datetime import datetime, timezone
from functools import lru_cache
from pathlib import Path

import xarray as xr

# attributes that change from one run of the same computation to the next (a file's
# identity, as a resumed sweep's bitwise equality, is everything else)
RUN_ATTRIBUTES = ("history", "date_created")


# seconds git may take to name the checkout's revision: a slow or hung git (a network file
# system, a lock) leaves the plain version, never a failed or stalled run
GIT_TIMEOUT = 2.0


def git_revision(root: Path, timeout: float = GIT_TIMEOUT) -> str | None:
    """``g<hash>`` of the commit checked out in ``root``, ``.dirty`` added where a tracked
    file differs from it; None where ``root`` is not the top of a git checkout (an installed
    copy: its folder may sit inside another project's repository, whose revision is not
    this package's) or git is missing, fails or takes longer than ``timeout`` seconds."""
    import signal
    import subprocess

    if not (root / ".git").exists() or not (root / "pyproject.toml").is_file():
        return None
    # --exclude=*: the commit's hash even where tags exist (describe would name the tag)
    command = ["git", "-C", str(root), "describe", "--always", "--dirty", "--exclude=*"]
    # GIT_OPTIONAL_LOCKS=0: reading the revision never writes the index (describe --dirty
    # refreshes it), so it cannot collide with a commit being made
    env = {**os.environ, "GIT_OPTIONAL_LOCKS": "0"}
    try:
        # a session of its own: on a timeout its whole group is killed, so no child of git
        # (a hook, a credential helper) keeps the pipe, and the wait, open
        with subprocess.Popen(
            command,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
            env=env,
            start_new_session=True,
        ) as proc:
            try:
                text = proc.communicate(timeout=timeout)[0].strip()
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.communicate()
                return None
    except (OSError, ValueError, subprocess.SubprocessError):  # no git, not executable
        return None
    commit, dirty = (text[: -len("-dirty")], True) if text.endswith("-dirty") else (text, False)
    if proc.returncode != 0 or not commit or any(c not in "0123456789abcdef" for c in commit):
        return None
    return f"g{commit}" + (".dirty" if dirty else "")


@lru_cache(maxsize=1)
def package_version() -> str:
    """This package's version, with the git revision of its checkout when it runs from one
    (PEP 440's local part: ``0.1.0+g1a2b3c4``, ``0.1.0+g1a2b3c4.dirty`` with uncommitted
    changes to tracked files); the plain version otherwise. Read once per process, as the
    code hash is (``sweep.store.code``): an edit made later belongs to the next process."""
    from sweep.version import __version__

    revision = git_revision(Path(__file__).resolve().parents[2])  # the checkout of sweep/
    return __version__ if revision is None else f"{__version__}+{revision}"


def provenance() -> dict:
    """Attributes that say how a file was made: conventions, this package's version with
    its git revision (:func:`package_version`) and the versions of what computed and wrote
    it (ACDD's ``date_created``, UTC)."""
    import platform

    import dask
    import netCDF4
    import numba
    import numpy
    import xarray

    version = package_version()
    return {
        "Conventions": "CF-1.11",
        "source": f"beam-slider-sweep {version}",
        # the version alone, also where ``source`` is another's (a point's run names its
        # sweep file there)
        "package_version": version,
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
    """A CF ``history`` entry: UTC time and the command as typed (``argv``, quoted for a
    shell: ``--out 'my run.nc'`` read back as two words unquoted), or ``api``, the call with
    its arguments, when called from Python."""
    import shlex

    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    if argv is None:
        return f"{stamp}: {api}"
    return f"{stamp}: python -m sweep {shlex.join(str(a) for a in argv)}"


def state_source(ds: xr.Dataset) -> str:
    """Where an initial state comes from, for a run's ``initial_state`` attribute: its file
    (when it was read from one) and which state of it: a run's final state at its time, or
    a sweep point's final state at that point's coordinates."""
    import numpy as np

    path = ds.encoding.get("source")
    where = f"the file {str(path)!r}" if path else "a Dataset in memory"
    if "final_time" in ds:
        t = float(np.asarray(ds["final_time"].values).reshape(()))
        return f"{where}: the final state of a run, at t = {t!r}"
    from sweep.params import MODEL_NAMES

    at = [
        f"{name} = {coord.values.reshape(()).item()!r}"
        for name, coord in ds.coords.items()
        if coord.size == 1 and name in (*MODEL_NAMES, "direction")
    ]
    spec = f" (sweep spec {ds.attrs['spec_hash']})" if "spec_hash" in ds.attrs else ""
    point = f" at {', '.join(at)}" if at else ""
    return f"{where}: the final state of a sweep point{point}{spec}"
