"""A sweep store's life cycle around ``sweep.run``: is the file there already this sweep
(finished, stale, another's), what the file records of its sweep, what a failed write or an
interruption keeps, and what the log says of the finished file (points not ok, unsettled)
and of the disk before it is written. ``parts.py`` keeps the chunks and their checksums,
``writer.py`` writes the netCDF maps, ``files.py`` the atomic files and the lock."""

from __future__ import annotations

import logging
import shutil
from contextlib import contextmanager
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr

from kernels import status
from sweep.errors import SweepError
from sweep.spec import SweepSpec
from sweep.spec import limits as limits_mod
from sweep.store.code import PACKAGE_FOLDER, code_hash
from sweep.store.files import writing
from sweep.store.lineage import provenance
from sweep.store.manifest import read_manifest
from sweep.store.parts import ChunkStore, parts_of, remove_parts

log = logging.getLogger("sweep")


def finished_store(path: Path) -> tuple[str | None, int]:
    """(spec_hash, failed_chunks) of a finished sweep file; (None, 0) if it is not one."""
    try:
        with netCDF4.Dataset(path) as nc:
            return getattr(nc, "spec_hash", None), int(getattr(nc, "failed_chunks", 0))
    except (OSError, RuntimeError, ValueError):
        return None, 0


def file_code_hash(path: Path) -> str | None:
    """The ``code_hash`` a finished sweep file records (None for a file without one)."""
    try:
        with netCDF4.Dataset(path) as nc:
            value = getattr(nc, "code_hash", None)
    except (OSError, RuntimeError, ValueError):
        return None
    return value if isinstance(value, str) else None


class KeptChunks:
    """Chunks of this sweep kept in its parts folder so far, for the messages that say what
    an interruption or a write failure keeps."""

    def __init__(self, chunks: ChunkStore):
        self.chunks = chunks
        self.kept = 0

    def kept_message(self) -> str:
        return (
            f"The {self.kept} of {self.chunks.n_chunks} chunks finished so far are kept in "
            f"{str(self.chunks.parts)!r}"
        )


@contextmanager
def writing_store(what: Path, kept: KeptChunks | None = None):
    """``files.writing`` for the store: a failure says what is kept and how to resume. HDF5's
    failed writes reach here as RuntimeError from netCDF4 (disk full in the file itself)."""
    resume = "then rerun the same sweep to resume"

    def so_far() -> str:  # counted at the failure: the count at the block's start said
        # "the 0 of 100 chunks" of a disk that filled once all 100 were kept
        return f" {kept.kept_message()};" if kept is not None else ""

    with writing(what, lambda: f"{so_far()} free some space or fix the permissions, {resume}"):
        try:
            yield
        except RuntimeError as err:
            if isinstance(err, SweepError):
                raise
            raise SweepError(
                f"cannot write {str(what)!r}: {err}{free_space(what)}.{so_far()} check the disk "
                f"(space, permissions), {resume}"
            ) from None


# below this much free space an HDF5 write failure is most likely the disk being full
NEARLY_FULL = 16 * 2**20


def free_space(what: Path) -> str:
    """ ", the disk holding it has only … free" where that explains HDF5's bare "NetCDF: HDF
    error" (a full disk reaches netCDF4 as that, without ENOSPC)."""
    free = _free_bytes(what)
    if free is None or free >= NEARLY_FULL:
        return ""
    return f" (the disk holding it has only {limits_mod.format_bytes(free)} free: most likely full)"


# what a sweep writes beside its store (parts.parts_of, io.lock_of): the store's name with
# each suffix must fit the file system's NAME_MAX
STORE_BESIDE = {".parts": "its parts folder", ".lock": "its lock file"}


def other_sweeps_parts(parts: Path, spec: SweepSpec) -> str:
    """What a parts folder beside a finished store holds if it is not that sweep's own
    leftovers ("" if it is, or has no manifest): the chunks of an interrupted run of another
    spec (an --overwrite that was stopped) are not this sweep's to delete."""
    try:
        manifest = read_manifest(parts) if parts.is_dir() else None
    except ValueError:
        return "a damaged manifest"
    if manifest is None or manifest["spec_hash"] == spec.hash:
        return ""
    return f"the chunks of another sweep (spec {manifest['spec_hash']})"


def finished_here(store: Path, spec: SweepSpec, overwrite: bool) -> bool:
    """True if ``store`` already holds this sweep complete (leftover parts are removed);
    refuse a store of anything else unless ``overwrite``."""
    if not store.exists():
        return False
    previous, previous_failed = finished_store(store)
    theirs = file_code_hash(store) if previous == spec.hash else None
    stale = theirs is not None and theirs != code_hash()
    if stale and not overwrite:
        # the same sweep by other code: its numbers are that code's (the rule: never
        # mixed, for a finished file too: a rerun after an upgrade must not keep the old
        # spectra or peaks in silence); with overwrite it is recomputed
        raise SweepError(
            f"store {str(store)!r} holds this sweep computed by other code (code {theirs}; "
            f"this code is {code_hash()}, from {str(PACKAGE_FOLDER)!r}); rerun with --overwrite "
            "(overwrite=True) to recompute it with this code, or choose another store"
        )
    if previous == spec.hash and previous_failed == 0 and not stale:
        parts = parts_of(store)
        other = other_sweeps_parts(parts, spec)
        if other:
            log.warning(
                "left %s in place: it holds %s, not this finished sweep's leftovers; rerun "
                "that sweep with --overwrite (overwrite=True), as it was started, to finish it "
                "in place of this store, or remove the folder", parts, other,
            )  # fmt: skip
        else:
            remove_parts(parts)
        log.info("%s already holds this sweep (spec %s): nothing to compute", store, spec.hash)
        return True
    if previous != spec.hash and not overwrite:
        raise ValueError(
            f"store {str(store)!r} exists and holds "
            + (f"another sweep (spec {previous})" if previous else "something else")
            + "; choose another store or pass overwrite=True (--overwrite)"
        )
    return False  # the same sweep with failed chunks (retried), or overwrite


def file_attributes(spec: SweepSpec, history: str) -> dict:
    attrs = {
        **provenance(),
        "title": f"beam with a slider: ({', '.join(spec.axes)}) sweep "
        "(Dumont, Kuttler, Shillor 2003)",
        "history": history,
        "spec": spec.to_json(),
        "spec_hash": spec.hash,
        "code_hash": code_hash(),  # the code every chunk was computed by (sweep.store.code)
        "grid_axes": " ".join(spec.dims),
    }
    if spec.continuation:
        attrs["continuation_axis"] = spec.continuation["axis"]
        attrs["continuation_direction"] = spec.continuation["direction"]
    # netCDF has no boolean attributes: true/false as 1/0
    numerics = {
        k: int(v) if isinstance(v, bool) else v
        for k, v in spec.numerics.as_dict().items()
        if v is not None
    }
    return {**attrs, **spec.fixed, **numerics}


def warn_if_not_ok(ds: xr.Dataset) -> None:
    """Say how many points of the file are not ok, by status and with each status's advice:
    a sweep whose every point had its squares out of float64's range exited 0 and its log
    never said so; the file flags them, the log now does too."""
    codes = ds["status"].values.ravel()
    flagged = codes[codes != status.OK]
    if flagged.size == 0:
        return
    values, counts = np.unique(flagged, return_counts=True)
    named = zip(values.tolist(), counts.tolist(), strict=True)
    parts = [f"{n} {status.MEANINGS[c]} (status {c})" for c, n in named]
    advice = "; ".join(
        f"{status.MEANINGS[c]}: {status.ADVICE[c].format(at='')}" for c in values.tolist()
    )
    log.warning(
        "%d of %d points are not ok: %s (variable status). %s",
        flagged.size, codes.size, ", ".join(parts), advice,
    )  # fmt: skip


def warn_if_unsettled(spec: SweepSpec, unsettled: int) -> None:
    """Say how many points ran their window on a state that had not settled."""
    if unsettled == 0:
        return
    nm = spec.numerics
    log.warning(
        "%d of %d points had not settled after max_transient_periods = %d (variable steady = "
        "0, period 0): quasi-periodic or chaotic, or a transient too slow for it (the slowest "
        "mode decays at d*omega1^2/2 per unit time, numerics §10); raise max_transient_periods "
        "to tell which",
        unsettled,
        spec.n_points,
        nm.max_transient_periods,
    )


def warn_if_disk_short(store: Path, file_bytes: float) -> None:
    """The parts and the file each take up to the estimate: say so if the disk has less."""
    free = _free_bytes(store)
    if free is not None and 2 * file_bytes > free:
        log.warning(
            "%s may not fit: the sweep's parts and file take up to %s (uncompressed), the disk "
            "has %s free; a full disk stops the sweep with its finished chunks kept",
            store,
            limits_mod.format_bytes(2 * file_bytes),
            limits_mod.format_bytes(free),
        )


def _free_bytes(path: Path) -> int | None:
    """Free bytes on the disk that holds ``path`` (None where that cannot be asked)."""
    try:
        return shutil.disk_usage(path.parent if str(path.parent) else ".").free
    except OSError:
        return None
