"""Every chunk is tied to the code that computed it (``sweep.store.code``), and the Numba cache to
the kernels' code (``kernels.version``): a resume of chunks of other code and a worker
running other code are refused, never mixed into one file, and a kernel edit in any file
compiles afresh instead of loading a stale function.

The sweeps use the tiny grid of ``test_adversarial``; the cache tests run a fresh Python on a
temporary copy of the package, with a one-line kernel of their own, so they compile in
about a second and never touch the real files or the user's cache.
"""

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np
import pytest
import xarray as xr

import sweep
from kernels import version
from sweep.cli.commands import main
from sweep.engine import dispatch
from sweep.engine.compute import CODE_KEY, compute_points
from sweep.spec.grid import make_spec
from sweep.store import code, parts
from sweep.store.manifest import MANIFEST, manifest_checksum
from sweep.store.parts import JOURNAL, ChunkStore
from tests.adversary import GRID, NUMERICS, TOML, clean, run

FOREIGN = "f0f0f0f0f0f0f0f0"  # the code hash of "another version of the package"
REPO = Path(__file__).resolve().parents[1]


def parts_of(store: Path) -> Path:
    return store.with_name(store.name + ".parts")


def write_parts(store: Path, chunks=(0, 1, 2)) -> ChunkStore:
    """What a sweep of GRID with chunk size 1 leaves after finishing ``chunks``."""
    spec = make_spec(GRID, None, NUMERICS)
    chunk_store = ChunkStore.open(store, spec, 1, "test")
    for i in chunks:
        lo, hi = chunk_store.chunk_range(i)
        chunk_store.write_chunk(i, compute_points(spec, spec.points(lo, hi)))
    return chunk_store


def write_foreign_parts(store: Path, monkeypatch, chunks=(0, 1)) -> ChunkStore:
    """The parts that another version of the code (code hash FOREIGN) left unfinished."""
    with monkeypatch.context() as m:
        m.setattr(parts, "code_hash", lambda: FOREIGN)
        return write_parts(store, chunks)


def warnings_of(caplog) -> str:
    return "\n".join(r.getMessage() for r in caplog.records if r.levelname == "WARNING")


def chunk_codes(folder: Path) -> dict[str, str]:
    out = {}
    for path in sorted(folder.glob("chunk-*.npz")):
        with np.load(path) as npz:
            out[path.name] = str(npz["__code_hash__"])
    return out


# --- the store: chunks and file record their code; other code's chunks are not resumed --


def test_the_file_and_its_chunks_record_the_code(tmp_path, reference):
    assert reference.attrs["code_hash"] == code.code_hash()
    folder = write_parts(tmp_path / "maps.nc", chunks=(0,)).parts
    assert chunk_codes(folder) == {"chunk-000000.npz": code.code_hash()}
    assert json.loads((folder / MANIFEST).read_text())["code_hash"] == code.code_hash()


def test_a_finished_file_of_other_code_is_refused_not_kept_in_silence(tmp_path, client,
                                                                       reference):  # fmt: skip
    """The same sweep finished by other code (its file's code_hash): a rerun refuses with
    both hashes instead of calling it done, the file untouched; --overwrite recomputes it
    with this code, bitwise the reference."""
    import netCDF4

    store = tmp_path / "maps.nc"
    run(store, client).close()
    with netCDF4.Dataset(store, "a") as nc:
        nc.code_hash = FOREIGN
    before = store.read_bytes()
    with pytest.raises(sweep.SweepError) as refused:
        run(store, client)
    message = str(refused.value)
    assert f"holds this sweep computed by other code (code {FOREIGN}; this code is" in message
    assert "rerun with --overwrite (overwrite=True) to recompute it" in message
    assert store.read_bytes() == before
    xr.testing.assert_identical(clean(run(store, client, overwrite=True)), reference)


def test_a_resume_of_chunks_of_other_code_is_refused(tmp_path, client, reference, monkeypatch,
                                                     capsys, caplog):  # fmt: skip
    """Chunks left by another version: refused (exit 1) with both hashes and what to do, the
    chunks kept as they are; --overwrite recomputes everything with this code."""
    store = tmp_path / "maps.nc"
    folder = write_foreign_parts(store, monkeypatch).parts
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    with pytest.raises(sweep.SweepError) as refused:
        run(store, client)
    message = str(refused.value)
    for text in (
        f"store {str(store)!r} has an unfinished sweep of this spec (2 chunk file(s) in",
        f"computed by other code (code {FOREIGN}, this code {code.code_hash()}",
        "rerun with --overwrite (overwrite=True) to recompute them all, or resume with the "
        "code that wrote them",
    ):
        assert text in message, message
    assert not store.exists()
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before

    toml = tmp_path / "g.toml"
    toml.write_text(TOML)
    argv = ["run", str(toml), "--out", str(store), "--no-figures", "--no-progress"]
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 1
    assert f"code {FOREIGN}, this code {code.code_hash()}" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before

    xr.testing.assert_identical(clean(run(store, client, overwrite=True)), reference)
    assert f"computed by other code (code {FOREIGN}, this code" in warnings_of(caplog)


def test_parts_of_a_version_before_code_hashes_are_refused(tmp_path, client, reference):
    """A manifest of format 2 (no code hash): its chunks' code is unknown, so refused too."""
    store = tmp_path / "maps.nc"
    folder = write_parts(store, chunks=(0,)).parts
    manifest = json.loads((folder / MANIFEST).read_text())
    body = {k: v for k, v in manifest.items() if k not in ("checksum", "code_hash")}
    body["format"] = 2
    (folder / MANIFEST).write_text(json.dumps({**body, "checksum": manifest_checksum(body)}))
    with pytest.raises(sweep.SweepError, match=r"computed by other code \(code hash unknown"):
        run(store, client)
    xr.testing.assert_identical(clean(run(store, client, overwrite=True)), reference)


def test_a_chunk_of_other_code_in_this_codes_folder_is_recomputed(
    tmp_path, client, reference, monkeypatch, caplog
):
    """One chunk file of other code, journal line and all, copied among this code's."""
    store, foreign = tmp_path / "maps.nc", tmp_path / "other.nc"
    folder = write_parts(store, chunks=(1,)).parts
    other = write_foreign_parts(foreign, monkeypatch, chunks=(0,)).parts
    shutil.copy(other / "chunk-000000.npz", folder)
    with open(folder / JOURNAL, "a") as journal:
        journal.write((other / JOURNAL).read_text())
    xr.testing.assert_identical(clean(run(store, client)), reference)
    assert f"chunk-000000.npz (computed by other code (code {FOREIGN}" in warnings_of(caplog)


# --- workers: a result of other code is never written ----------------------------------


def wait_for(predicate, seconds=60.0) -> bool:
    deadline = time.time() + seconds
    while time.time() < deadline:
        if predicate():
            return True
        time.sleep(0.02)
    return False


@pytest.mark.parametrize("reported", [{"code_hash": FOREIGN, "folder": "/elsewhere/sweep"}, None])
def test_a_worker_running_other_code_is_refused(tmp_path, client, reference, monkeypatch,
                                                reported):  # fmt: skip
    """The task of chunk 2 runs on "another version" (its result reports another code hash,
    or none, as a version before code hashes would): the sweep stops with a SweepError that
    names the worker and both hashes, chunk 2 is never written, the chunks 0 and 1 finished
    before it are kept, and the rerun with the right code resumes to the clean file."""
    store = tmp_path / "maps.nc"
    real = dispatch.compute_chunk

    def other_version(spec_json, start, stop, token):
        result = real(spec_json, start, stop, token)
        if start != 2:
            return result
        # the others first, so that the refusal has chunks to keep
        wait_for(lambda: len(list(parts_of(store).glob("chunk-00000[01].npz"))) == 2)
        if reported is None:
            del result[CODE_KEY]
        else:
            result[CODE_KEY] = reported
        return result

    monkeypatch.setattr(dispatch, "compute_chunk", other_version)
    with pytest.raises(sweep.SweepError) as refused:
        run(store, client)
    message = str(refused.value)
    workers = list(client.scheduler_info()["workers"])
    theirs = f"code {FOREIGN}, its sweep package in '/elsewhere/sweep'" if reported else (
        "code unknown: a version before tasks reported it")  # fmt: skip
    for text in (
        f"the dask worker {workers[0]} runs other code than this client ({theirs}; this "
        f"client's code {code.code_hash()}",
        "its result for chunk 2 is not written",
        "The 2 of 3 chunks finished so far are kept",
    ):
        assert text in message, message
    assert not store.exists()
    assert chunk_codes(parts_of(store)) == {
        "chunk-000000.npz": code.code_hash(),
        "chunk-000001.npz": code.code_hash(),
    }
    monkeypatch.setattr(dispatch, "compute_chunk", real)
    xr.testing.assert_identical(clean(run(store, client)), reference)


# --- the hash: what it covers ------------------------------------------------------------


def copy_package(folder: Path) -> Path:
    """The package's sources (kernels/ and sweep/, no caches) under ``folder``."""
    for name in ("kernels", "sweep"):
        shutil.copytree(REPO / name, folder / name, ignore=shutil.ignore_patterns("__pycache__"))
    return folder


def append(path: Path, text: str = "\n# an edit that changes no number\n") -> None:
    path.write_text(path.read_text() + text)


def test_an_edit_deep_in_any_wing_changes_the_hashes(tmp_path):
    """Both hashes are of the package trees, walked (no list of modules to go stale): an
    edit to a file deep in a wing, or a file added to one, changes them. A kernel loaded
    from the cache of other kernel files would be a wrong number with status ok."""
    copy = copy_package(tmp_path)
    kernels_before = version.kernels_hash(copy / "kernels")
    before = code.code_hash_of(kernels_before, copy / "sweep")
    assert kernels_before == version.kernels_hash(REPO / "kernels")  # the copy is the tree

    append(copy / "sweep" / "analysis" / "verdict.py")  # a sweep wing's file
    after_verdict = code.code_hash_of(kernels_before, copy / "sweep")
    assert after_verdict != before
    assert version.kernels_hash(copy / "kernels") == kernels_before  # nothing to recompile

    (copy / "sweep" / "figures" / "extra.py").write_text("X = 1\n")  # a file added
    after_added = code.code_hash_of(kernels_before, copy / "sweep")
    assert after_added not in (before, after_verdict)

    append(copy / "kernels" / "lanes" / "block.py")  # deep in a kernels wing
    kernels_after = version.kernels_hash(copy / "kernels")
    assert kernels_after != kernels_before
    assert code.code_hash_of(kernels_after, copy / "sweep") != after_added

    # a file moved between wings, bytes unchanged, is another tree
    moved = copy_package(tmp_path / "moved")
    (moved / "kernels" / "step" / "select.py").rename(moved / "kernels" / "point" / "select.py")
    assert version.kernels_hash(moved / "kernels") != version.kernels_hash(REPO / "kernels")


def test_the_hashed_files_are_every_file_of_every_wing():
    hashed = {p.relative_to(REPO).as_posix() for p in version.source_files(REPO / "sweep")}
    hashed |= {p.relative_to(REPO).as_posix() for p in version.source_files(REPO / "kernels")}
    on_disk = {
        p.relative_to(REPO).as_posix()
        for top in ("sweep", "kernels")
        for p in (REPO / top).rglob("*.py")
    }
    assert hashed == on_disk
    assert {"kernels/lanes/block.py", "sweep/analysis/verdict.py", "sweep/cli/maps.py"} <= hashed


# --- the Numba cache: one folder per version of the kernels ------------------------------


def test_this_process_compiles_into_the_folder_of_its_kernels_hash():
    from kernels.lanes.pool import run_pool

    folder = Path(numba.config.CACHE_DIR)
    assert folder.name == version.KERNELS_HASH
    assert run_pool._cache._cache_path.startswith(str(folder) + os.sep)


PROBE = """from kernels.jit import njit  # the one door to Numba, as every kernel file


@njit(cache=True)
def probe(x):
    return x + 1.0
"""
SHOW = """
import json, numba
from kernels import version
from kernels.probe import probe
probe(1.0)
print(json.dumps({"hash": version.KERNELS_HASH, "cache": numba.config.CACHE_DIR,
                  "hits": sum(probe.stats.cache_hits.values())}))
"""


def fresh_process(copy: Path, env: dict) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", SHOW],
        cwd=copy,
        env={**os.environ, "PYTHONPATH": str(copy), **env},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_a_kernel_edit_in_another_file_never_loads_a_stale_function(tmp_path):
    """Numba's own cache checks only a function's own file: after an edit of status.py it
    would load probe's old machine code. Keyed by the kernels' hash, the edited copy gets a
    folder of its own, below the user's NUMBA_CACHE_DIR."""
    copy = copy_package(tmp_path / "copy")
    (copy / "kernels" / "probe.py").write_text(PROBE)
    user = tmp_path / "numba-cache"
    env = {"NUMBA_CACHE_DIR": str(user)}

    first = fresh_process(copy, env)
    assert first["hash"] == version.kernels_hash(copy / "kernels")
    assert first["cache"] == str(user / first["hash"])
    assert first["hits"] == 0
    assert list((user / first["hash"]).rglob("probe.probe-*.nbi"))  # it landed there
    assert fresh_process(copy, env)["hits"] == 1  # and the next process loads it from there

    append(copy / "kernels" / "status.py")
    edited = fresh_process(copy, env)
    assert edited["hash"] != first["hash"]
    assert edited["cache"] == str(user / edited["hash"])
    assert edited["hits"] == 0  # compiled afresh, not loaded from the other version's folder


def test_the_default_cache_folder_and_its_fallback(tmp_path, monkeypatch):
    xdg = tmp_path / "xdg"
    assert version.default_base({"XDG_CACHE_HOME": str(xdg)}) == xdg / "beam-slider" / "numba"
    relative = version.default_base({"XDG_CACHE_HOME": "relative"})  # ignored, as XDG says
    assert relative == Path.home() / ".cache" / "beam-slider" / "numba"
    assert version.cache_dir("0123456789abcdef", str(xdg)) == xdg / "0123456789abcdef"

    blocked = tmp_path / "a-file"  # a base that cannot be a folder (root ignores modes)
    blocked.write_text("")
    monkeypatch.setattr(version.tempfile, "tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    with pytest.warns(RuntimeWarning, match=r"cannot write the Numba cache folder .*a-file/0123"):
        fallback = version.cache_dir("0123456789abcdef", str(blocked))
    uid = os.getuid()
    assert fallback == tmp_path / "tmp" / f"beam-slider-{uid}" / "numba" / "0123456789abcdef"
    (tmp_path / "tmp" / f"beam-slider-{uid}").chmod(0o777)  # writable by others: not trusted
    with pytest.warns(RuntimeWarning, match=r"Numba's own cache"):
        assert version.cache_dir("0123456789abcdef", str(blocked)) is None
