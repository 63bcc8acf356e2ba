"""The parts folder of a sweep: finished chunks, kept until the netCDF file is complete.

``<store>.parts/`` holds, for one spec:

- ``manifest.json``: the spec, its hash, the hash of the code that computes it
  (``sweep.store.code``), the chunking and the history, with a SHA-256 of all of that
  (``checksum``), written once through an atomic rename (read by ``sweep.store.manifest``);
- ``chunk-NNNNNN.npz``: chunk N's results, with the spec hash, the code hash and the
  chunk's (index, first point, end point) inside (``__spec_hash__``, ``__code_hash__``,
  ``__range__``), written to a temporary name and renamed, so a chunk file is either whole
  or absent;
- ``checksums.sha256``: one line per chunk file, its SHA-256 (``sha256sum -c`` reads it),
  appended before the file is renamed into place.

A resume reuses a chunk file only if its checksum is the one recorded, its header names
this spec, this code and this chunk, and its arrays have the expected names, shapes and
types; any other chunk file is recomputed with a warning that names it. A manifest of this
spec but of other code (an edited kernel, another NumPy) is refused (SweepError) rather than
its chunks recomputed: a comment edited or a library upgraded changes the hash too, and a
long sweep's chunks are not thrown away unless asked (``overwrite``), while going back to
the code that wrote them resumes. A manifest that is missing is a fresh start (with a
warning naming the files that will not be reused); one that is damaged, edited or of another
spec is refused with what to remove (``overwrite`` discards it instead). Files whose names
a sweep does not write are never read and never removed.

Two sweeps cannot write one store at once: ``io.store_lock`` holds ``<store>.lock``.
"""

from __future__ import annotations

import io
import json
import logging
import os
import re
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from sweep.errors import SweepError
from sweep.spec import SweepSpec
from sweep.store.code import code_hash, differs
from sweep.store.files import atomic_path, lock_of
from sweep.store.manifest import (
    MANIFEST,
    MANIFEST_FORMAT,
    different_spec_message,
    digest,
    manifest_checksum,
    other_code_message,
    read_manifest,
)
from sweep.variables import extra_size, map_variables

log = logging.getLogger("sweep")

JOURNAL = "checksums.sha256"
_CHUNK_NAME = re.compile(r"chunk-(\d{6,})\.npz")
_JOURNAL_LINE = re.compile(r"([0-9a-f]{64})  (\S+)")
SHOWN = 8  # file names a warning lists before "and N more"


def parts_of(store: Path) -> Path:
    return store.with_name(store.name + ".parts")


def _listing(names: list[str]) -> str:
    shown = ", ".join(names[:SHOWN])
    return shown + (f" and {len(names) - SHOWN} more" if len(names) > SHOWN else "")


class ChunkStore:
    """The parts folder of one sweep (module docstring)."""

    def __init__(self, store: Path, spec: SweepSpec, chunk_size: int, history: str):
        self.store = store
        self.parts = parts_of(store)
        self.spec = spec
        self.chunk_size = chunk_size
        self.history = history
        self.code_hash = code_hash()  # of this process: what its chunks are computed by

    @property
    def n_chunks(self) -> int:
        return -(-self.spec.n_points // self.chunk_size)

    def chunk_range(self, i: int) -> tuple[int, int]:
        start = i * self.chunk_size
        return start, min(start + self.chunk_size, self.spec.n_points)

    def chunk_path(self, i: int) -> Path:
        return self.parts / f"chunk-{i:06d}.npz"

    @property
    def journal(self) -> Path:
        return self.parts / JOURNAL

    @classmethod
    def open(
        cls, store: Path, spec: SweepSpec, chunk_size: int, history: str, overwrite: bool = False
    ) -> ChunkStore:
        """Reopen the parts folder of this spec (resume) or start a fresh one.

        Refuses (ValueError) a folder of another spec or with a damaged manifest, and
        (SweepError) one of this spec computed by other code, unless ``overwrite``, which
        discards it.
        """
        parts = parts_of(store)
        _refuse_non_folder(parts)
        damaged = False  # then its chunks are discarded as such, not as "no manifest"
        try:
            manifest = read_manifest(parts)
        except ValueError:
            if not overwrite:
                raise
            log.warning("overwrite: discarding %s (its manifest is damaged)", parts)
            manifest, damaged = None, True
        same_spec = manifest is not None and (
            manifest["spec_hash"] == spec.hash and manifest["spec"] == spec.canonical()
        )
        if same_spec and manifest["code_hash"] != code_hash():
            if not overwrite:
                raise SweepError(other_code_message(store, parts, manifest["code_hash"]))
            log.warning(
                "overwrite: discarding the unfinished sweep in %s, computed by other code (%s)",
                parts,
                differs(manifest["code_hash"]),
            )
        elif manifest is not None:
            if same_spec:
                self = cls(store, spec, int(manifest["chunk_size"]), manifest["history"])
                if self.chunk_size != chunk_size:
                    log.info(
                        "resuming %s with its chunk size %d (asked %d)",
                        store,
                        self.chunk_size,
                        chunk_size,
                    )
                self._remove_leftovers()
                return self
            if not overwrite:
                raise ValueError(different_spec_message(store, parts, manifest, spec))
            log.warning(
                "overwrite: discarding the unfinished sweep %s in %s", manifest["spec_hash"], parts
            )
        self = cls(store, spec, chunk_size, history)
        self._start_fresh(had_manifest=manifest is not None, damaged=damaged)
        return self

    def _start_fresh(self, had_manifest: bool, damaged: bool = False) -> None:
        """A new manifest and an empty journal; chunk files already there are removed."""
        old = sorted(p.name for p in self.parts.glob("chunk-*.npz") if _is_ours(p))
        if old:
            why = "discarded by overwrite" if had_manifest else "the folder has no manifest"
            if damaged:
                why = "its manifest is damaged or unreadable, discarded by overwrite"
            log.warning(
                "%s: %d chunk file(s) that cannot be verified (%s) will be recomputed: %s",
                self.parts,
                len(old),
                why,
                _listing(old),
            )
        self.parts.mkdir(exist_ok=True)
        for name in old:
            (self.parts / name).unlink()
        self._remove_leftovers()
        body = {
            "format": MANIFEST_FORMAT,
            "spec": self.spec.canonical(),
            "spec_hash": self.spec.hash,
            "code_hash": self.code_hash,
            "chunk_size": self.chunk_size,
            "n_points": self.spec.n_points,
            "n_chunks": self.n_chunks,
            "history": self.history,
        }
        text = json.dumps({**body, "checksum": manifest_checksum(body)})
        self.journal.write_text("")
        with atomic_path(self.parts / MANIFEST) as tmp:
            Path(tmp).write_text(text)

    def _remove_leftovers(self) -> None:
        """Temporary files of a killed write (ours: this process holds the lock)."""
        for path in self.parts.glob("*.tmp"):
            if path.is_file():
                path.unlink()

    def _read_journal(self, quiet: bool = False) -> dict[str, str]:
        """File name → recorded SHA-256; unreadable lines are skipped with a warning."""
        try:
            text = self.journal.read_text(errors="replace")
        except FileNotFoundError:
            return {}
        except OSError as err:  # a folder of that name, say: then nothing is recorded
            if not quiet:
                log.warning("%s cannot be read (%s): no chunk is reused", self.journal, err)
            return {}
        recorded, bad = {}, []
        for number, line in enumerate(text.splitlines(), 1):
            match = _JOURNAL_LINE.fullmatch(line)
            if match:
                recorded[match[2]] = match[1]  # a chunk recomputed later: its last line wins
            elif line.strip():
                bad.append(number)
        if bad and not quiet:
            log.warning(
                "%s: ignoring %d unreadable line(s): %s", self.journal, len(bad), bad[:SHOWN]
            )
        return recorded

    def recorded_count(self) -> int:
        """Chunk files present with a line in the journal (not yet checked further)."""
        names = self._read_journal(quiet=True)
        return sum((self.parts / name).is_file() for name in names)

    def verified(self) -> Iterator[tuple[int, dict]]:
        """(index, results) of every chunk file that passes all checks (module docstring).

        The others are named in one warning and left to be recomputed; files this sweep
        does not know are named in another and left alone.
        """
        recorded = self._read_journal()
        rejected, foreign = [], []
        for path in sorted(self.parts.iterdir()):
            name = path.name
            if name in (MANIFEST, JOURNAL) or name.endswith(".tmp"):
                continue  # a .tmp is the file being written now (older ones were removed)
            match = _CHUNK_NAME.fullmatch(name)
            if not match or not path.is_file():
                foreign.append(name)
                continue
            i = int(match[1])
            if i >= self.n_chunks:
                rejected.append(f"{name} (this sweep has chunks 0-{self.n_chunks - 1})")
                continue
            try:
                data = path.read_bytes()
            except OSError as err:
                rejected.append(f"{name} (unreadable: {err.strerror})")
                continue
            if name not in recorded:
                rejected.append(f"{name} (no checksum recorded in {JOURNAL})")
                continue
            if recorded[name] != digest(data):
                rejected.append(f"{name} (its SHA-256 differs from the one in {JOURNAL})")
                continue
            try:
                result = self._decode(i, data)
            except ValueError as err:
                rejected.append(f"{name} ({err})")
                continue
            yield i, result
        if rejected:
            log.warning(
                "%s: recomputing %d chunk file(s) that cannot be trusted: %s",
                self.parts,
                len(rejected),
                _listing(rejected),
            )
        if foreign:
            log.warning(
                "%s holds %d file(s) this sweep did not write, left alone: %s",
                self.parts,
                len(foreign),
                _listing(foreign),
            )

    def _decode(self, i: int, data: bytes) -> dict:
        """The results in a chunk file's bytes, after checking its header and arrays."""
        lo, hi = self.chunk_range(i)
        try:
            with np.load(io.BytesIO(data), allow_pickle=False) as npz:
                arrays = {k: npz[k] for k in npz.files}
        except Exception as err:  # a damaged zip raises any of several types
            raise ValueError(f"not a readable .npz file: {type(err).__name__}: {err}") from None
        header_hash = arrays.pop("__spec_hash__", None)
        if header_hash is None or str(header_hash) != self.spec.hash:
            raise ValueError(f"made by another spec ({header_hash}, this spec {self.spec.hash})")
        header_code = arrays.pop("__code_hash__", None)
        if header_code is None or str(header_code) != self.code_hash:
            theirs = None if header_code is None else str(header_code)
            raise ValueError(f"computed by other code ({differs(theirs)})")
        span = arrays.pop("__range__", None)
        if span is None or span.tolist() != [i, lo, hi]:
            got = None if span is None else span.tolist()
            raise ValueError(f"holds points {got}, chunk {i} is points {lo}-{hi - 1}")
        for name, v in map_variables(self.spec.numerics).items():
            shape = (hi - lo, *(extra_size(self.spec.numerics, e) for e in v.dims))
            value = arrays.get(name)
            if value is None or value.shape != shape or value.dtype != np.dtype(v.dtype):
                got = None if value is None else f"{value.dtype}{list(value.shape)}"
                raise ValueError(f"variable {name}: expected {v.dtype}{list(shape)}, got {got}")
        return arrays

    def write_chunk(self, i: int, result: dict) -> None:
        """Chunk i's file: its checksum goes into the journal before the file is renamed into
        place, so every chunk file in the folder has its line (module docstring)."""
        lo, hi = self.chunk_range(i)
        buffer = io.BytesIO()
        header = {
            "__spec_hash__": np.array(self.spec.hash),
            "__code_hash__": np.array(self.code_hash),
            "__range__": np.array([i, lo, hi]),
        }
        np.savez(buffer, **header, **result)
        data = buffer.getvalue()
        path = self.chunk_path(i)
        with atomic_path(path) as tmp:
            Path(tmp).write_bytes(data)
            with open(self.journal, "a") as journal:
                journal.write(f"{digest(data)}  {path.name}\n")

    def remove(self) -> None:
        """Remove this sweep's files and the folder (:func:`remove_parts`)."""
        remove_parts(self.parts)

    def remove_if_empty(self) -> bool:
        """Remove the folder if it holds no chunk file (a sweep that stopped before its first
        chunk leaves nothing behind); True if it did."""
        try:
            if any(self.parts.glob("chunk-*.npz")):
                return False
            remove_parts(self.parts)
        except OSError:
            return False
        return not self.parts.exists()


def _is_ours(path: Path) -> bool:
    """A file a sweep writes into its parts folder (manifest, journal, chunk, temporary)."""
    name = path.name
    ours = name in (MANIFEST, JOURNAL) or _CHUNK_NAME.fullmatch(name) or name.endswith(".tmp")
    return bool(ours) and path.is_file()


def remove_parts(parts: Path) -> None:
    """Remove a parts folder's own files, then the folder unless it holds files of others."""
    if not parts.is_dir():
        return
    stuck = []
    for path in parts.iterdir():
        if _is_ours(path):
            try:
                path.unlink()
            except OSError as err:  # the store is complete: a leftover is no failure
                stuck.append(f"{path.name} ({err.strerror or err})")
    if stuck:
        log.warning(
            "left %s in place: could not remove %s; the store is complete, remove them "
            "when you can", parts, _listing(stuck),
        )  # fmt: skip
        return
    try:
        parts.rmdir()
    except OSError:
        left = sorted(p.name for p in parts.iterdir())
        log.warning("left %s in place: it holds files no sweep wrote: %s", parts, _listing(left))


def _refuse_non_folder(parts: Path) -> None:
    if parts.exists() and not parts.is_dir():
        raise ValueError(
            f"{str(parts)!r} exists and is not a folder; this sweep keeps its finished chunks "
            "there: move or remove it"
        )


def check_store_path(store: Path) -> None:
    """Refuse a store path that exists but is no regular file (a FIFO would hang a read)."""
    for path, what in ((store, "store"), (lock_of(store), "lock file")):
        if path.exists() and not path.is_file():
            kind = "a folder" if path.is_dir() else "not a regular file (a FIFO, socket or device)"
            raise ValueError(f"{what} {str(path)!r} exists and is {kind}; choose another store")
    parts = parts_of(store)
    _refuse_non_folder(parts)
    if parts.is_dir() and not os.access(parts, os.W_OK | os.X_OK):
        raise ValueError(f"{str(parts)!r} is not writable; fix its permissions or remove it")
