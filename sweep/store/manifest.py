"""The manifest of a sweep's parts folder (``manifest.json``): the spec, its hash, the code
hash, the chunking and the history, with a SHA-256 of all of that; read back only if it can be
trusted, and the messages that say why a manifest is not this sweep's (another spec, another
code). ``sweep.store.parts`` keeps the chunks it describes."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from sweep.spec import SweepSpec
from sweep.store.code import differs

MANIFEST = "manifest.json"


MANIFEST_FORMAT = 3  # 3 records the code hash; 2 (before it) is read, to be refused as other code


_MANIFEST_KEYS = {"format", "spec", "spec_hash", "chunk_size", "n_points", "n_chunks", "history"}


def digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def manifest_checksum(body: dict) -> str:
    return digest(json.dumps(body, sort_keys=True).encode())


def read_manifest(parts: Path) -> dict | None:
    """The manifest of ``parts`` (None if it has none); ValueError if it cannot be trusted."""
    path = parts / MANIFEST

    def damaged(reason: str) -> ValueError:
        return ValueError(
            f"{str(path)!r} is damaged or was edited ({reason}); the chunks beside it cannot be "
            f"trusted: remove the folder {str(parts)!r} to start this sweep again (or pass "
            "overwrite=True, --overwrite)"
        )

    if not path.exists():
        if path.is_symlink():  # a damaged manifest, not a missing one ("has no manifest")
            raise damaged(f"a link to {os.readlink(path)!r}, which does not exist")
        return None

    try:
        manifest = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise damaged(f"not readable as JSON: {err}") from None
    if not isinstance(manifest, dict):
        raise damaged("not a JSON object")
    missing = (_MANIFEST_KEYS | {"checksum"}) - set(manifest)
    if missing:
        raise damaged(f"missing {sorted(missing)}; written by an older version?")
    body = {k: v for k, v in manifest.items() if k != "checksum"}
    if manifest["checksum"] != manifest_checksum(body):
        raise damaged("its checksum does not match its contents")
    if manifest["format"] not in (2, MANIFEST_FORMAT):
        raise damaged(f"format {manifest['format']!r}, this version reads {MANIFEST_FORMAT}")
    if manifest["format"] == 2:
        manifest["code_hash"] = None  # its chunks' code is unknown (ChunkStore.open)
    elif not isinstance(manifest.get("code_hash"), str):
        raise damaged(f"code_hash {manifest.get('code_hash')!r}")
    size, n_points, n_chunks = manifest["chunk_size"], manifest["n_points"], manifest["n_chunks"]
    if not all(type(v) is int and v >= 1 for v in (size, n_points, n_chunks)) or (
        n_chunks != -(-n_points // size)
    ):
        raise damaged(f"chunk_size {size!r}, n_points {n_points!r}, n_chunks {n_chunks!r}")
    return manifest


def other_code_message(store: Path, parts: Path, theirs: str | None) -> str:
    kept = sum(1 for _ in parts.glob("chunk-*.npz"))
    return (
        f"store {str(store)!r} has an unfinished sweep of this spec ({kept} chunk file(s) in "
        f"{str(parts)!r}) computed by other code ({differs(theirs)}: the kernels, the sweep's "
        "computing modules or the NumPy, SciPy or Numba versions differ); refusing to mix "
        "their results with this code's: rerun with --overwrite (overwrite=True) to "
        "recompute them all, or resume with the code that wrote them"
    )


def different_spec_message(store: Path, parts: Path, manifest: dict, spec: SweepSpec) -> str:
    """Why the manifest's sweep is not this one: its hash, and what differs. Equal hashes
    with different specs (a manifest edited, its checksum forged) were shown as
    "different spec (hash X, this spec X)"."""
    differences = _differences(manifest["spec"], spec.canonical())
    if manifest["spec_hash"] == spec.hash:
        return (
            f"{str(parts / MANIFEST)!r} records this spec's hash {spec.hash} but another spec "
            f"({differences}): it was edited; the chunks beside it cannot be trusted: remove "
            f"the folder {str(parts)!r} to start this sweep again (or pass overwrite=True, "
            "--overwrite)"
        )
    return (
        f"store {str(store)!r} holds an unfinished sweep of a different spec (hash "
        f"{manifest['spec_hash']}, this spec {spec.hash}; {differences}); refusing to mix "
        f"results: remove {str(parts)!r}, choose another store or pass overwrite=True "
        "(--overwrite)"
    )


def _differences(theirs, ours) -> str:
    """The entries of two canonical specs that differ: "fixed.E 0.5 there, 0.2 here"."""
    found: list[str] = []

    def walk(a, b, key: str) -> None:
        if isinstance(a, dict) and isinstance(b, dict):
            for name in sorted(set(a) | set(b), key=str):
                walk(a.get(name, "(none)"), b.get(name, "(none)"), f"{key}.{name}".lstrip("."))
        elif a != b:
            found.append(f"{key or 'spec'} {_brief(a)} there, {_brief(b)} here")

    walk(theirs, ours, "")
    if not found:
        return "the same entries, in another form"
    shown = "; ".join(found[:4])
    return shown + (f"; and {len(found) - 4} more" if len(found) > 4 else "")


def _brief(value) -> str:
    text = value if value == "(none)" else json.dumps(value)
    return text if len(text) <= 40 else text[:37] + "..."
