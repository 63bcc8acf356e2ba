"""The sweep under attack: damaged and foreign stores, locks, limits, schedulers, interrupts.

Each case asserts the exact outcome: refused with which message, or recovered to a file equal
to a clean run's (``xr.testing.assert_identical``, every value and attribute but the
history). The grids are tiny, so the whole file runs in well under a minute.
"""

import errno
import json
import math
import os
import re
import shutil
import signal
import socket
import stat
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import sweep
from kernels import status
from sweep.cli.commands import main
from sweep.engine import dispatch
from sweep.engine.compute import compute_points
from sweep.engine.scheduler import local_client
from sweep.spec import grid_file, limits
from sweep.spec.grid import make_spec
from sweep.store.manifest import MANIFEST
from sweep.store.parts import JOURNAL, ChunkStore
from sweep.store.writer import MapsWriter
from tests.adversary import GRID, NUMERICS, clean, exits, run
from tests.conftest import failing_first_chunk, sigint_default

OTHER = {"E": 0.5}  # another spec on the same grid


@pytest.fixture(scope="module")
def other_reference(tmp_path_factory, client):
    return clean(run(tmp_path_factory.mktemp("other") / "other.nc", client, OTHER))


def parts_of(store: Path) -> Path:
    return store.with_name(store.name + ".parts")


def write_parts(store: Path, fixed=None, chunks=(0, 1, 2)) -> ChunkStore:
    """What a sweep of (GRID, fixed) with chunk size 1 leaves after finishing ``chunks``."""
    spec = make_spec(GRID, fixed, NUMERICS)
    parts = ChunkStore.open(store, spec, 1, "test")
    for i in chunks:
        lo, hi = parts.chunk_range(i)
        parts.write_chunk(i, compute_points(spec, spec.points(lo, hi)))
    return parts


def warnings_of(caplog) -> str:
    return "\n".join(r.getMessage() for r in caplog.records if r.levelname == "WARNING")


# --- the parts folder: missing manifest, damaged, foreign, swapped chunks ------------------


@pytest.mark.parametrize("leftover", ["empty", "chunks"])
def test_parts_without_manifest_never_replace_a_finished_store(tmp_path, client, leftover):
    """A kill right after the final rename leaves chunk files (or an empty folder) without
    a manifest: a sweep of another spec must still refuse to replace the finished store."""
    store = tmp_path / "maps.nc"
    run(store, client).close()
    before = store.read_bytes()
    parts = parts_of(store)
    if leftover == "chunks":
        write_parts(store)
        (parts / MANIFEST).unlink()
    else:
        parts.mkdir()
    with pytest.raises(ValueError, match=r"exists and holds another sweep .*overwrite=True"):
        run(store, client, OTHER)
    assert store.read_bytes() == before


def test_leftover_parts_of_a_finished_store_are_cleaned(tmp_path, client, reference):
    store = tmp_path / "maps.nc"
    run(store, client).close()
    write_parts(store)
    (parts_of(store) / MANIFEST).unlink()
    xr.testing.assert_identical(clean(run(store, client)), reference)
    assert not parts_of(store).exists()


def test_another_sweeps_parts_beside_a_finished_store_are_kept(tmp_path, client, caplog):
    """a finished store of spec A rerun beside the parts of an interrupted
    --overwrite run of spec B deleted B's chunks without a word; they are B's to resume."""
    store = tmp_path / "maps.nc"
    run(store, client).close()
    write_parts(store, OTHER)
    kept = sorted(p.name for p in parts_of(store).iterdir())
    with caplog.at_level("WARNING", logger="sweep"):
        run(store, client).close()
    assert sorted(p.name for p in parts_of(store).iterdir()) == kept
    assert "it holds the chunks of another sweep (spec" in caplog.text
    # and the advice works: that sweep resumes with --overwrite, as it was started
    assert "rerun that sweep with --overwrite" in caplog.text


def test_an_undeletable_chunk_after_a_complete_sweep(tmp_path, client, reference, caplog,
                                                    monkeypatch):  # fmt: skip
    """one chunk file that cannot be removed after an otherwise complete sweep
    was a PermissionError and exit 1; the store is complete, so it is a warning."""
    real_unlink = Path.unlink

    def unlink(path, *args, **kw):
        if path.name == "chunk-000001.npz":
            raise PermissionError(13, "Permission denied", str(path))
        return real_unlink(path, *args, **kw)

    monkeypatch.setattr(Path, "unlink", unlink)
    store = tmp_path / "maps.nc"
    with caplog.at_level("WARNING", logger="sweep"):
        xr.testing.assert_identical(clean(run(store, client)), reference)
    assert "could not remove chunk-000001.npz (Permission denied)" in caplog.text
    assert (parts_of(store) / "chunk-000001.npz").exists()


def test_chunks_without_manifest_are_recomputed_not_reused(tmp_path, client, reference, caplog):
    """Another spec's chunk files in a manifest-less folder: none is reused (E = 0.5's
    numbers must not appear under E = 0.2)."""
    store = tmp_path / "maps.nc"
    write_parts(store, OTHER)
    (parts_of(store) / MANIFEST).unlink()
    xr.testing.assert_identical(clean(run(store, client)), reference)
    text = warnings_of(caplog)
    assert "3 chunk file(s) that cannot be verified (the folder has no manifest)" in text
    assert "chunk-000000.npz, chunk-000001.npz, chunk-000002.npz" in text


def edit_manifest(parts: Path, change, fix_checksum=False):
    path = parts / MANIFEST
    manifest = json.loads(path.read_text())
    change(manifest)
    if fix_checksum:  # a forger who also recomputes the checksum
        from sweep.store.manifest import manifest_checksum

        body = {k: v for k, v in manifest.items() if k != "checksum"}
        manifest["checksum"] = manifest_checksum(body)
    path.write_text(json.dumps(manifest))


@pytest.mark.parametrize(
    "tamper,reason",
    [
        (
            lambda p: edit_manifest(p, lambda m: m.update(chunk_size=2)),
            "its checksum does not match its contents",
        ),
        (lambda p: edit_manifest(p, lambda m: m.pop("n_points")), r"missing \['n_points'\]"),
        (
            lambda p: edit_manifest(p, lambda m: m.update(chunk_size=0), fix_checksum=True),
            "chunk_size 0",
        ),
        (lambda p: (p / MANIFEST).write_text("{not json"), "not readable as JSON"),
        (lambda p: (p / MANIFEST).write_text(""), "not readable as JSON"),
        (lambda p: (p / MANIFEST).write_text("[1, 2]"), "not a JSON object"),
    ],
)
def test_tampered_manifest_is_refused(tmp_path, client, reference, tamper, reason):
    store = tmp_path / "maps.nc"
    parts = write_parts(store, chunks=(0, 1)).parts
    tamper(parts)
    with pytest.raises(ValueError, match=rf"manifest.json' is damaged or was edited \({reason}"):
        run(store, client)
    assert not store.exists() and len(list(parts.glob("chunk-*.npz"))) == 2
    # overwrite discards the folder and recomputes everything
    xr.testing.assert_identical(clean(run(store, client, overwrite=True)), reference)


def test_manifest_of_another_spec_is_refused_then_overwritten(tmp_path, client, reference):
    store = tmp_path / "maps.nc"
    write_parts(store, OTHER, chunks=(0,))
    with pytest.raises(ValueError, match=r"holds an unfinished sweep of a different spec"):
        run(store, client)
    xr.testing.assert_identical(clean(run(store, client, overwrite=True)), reference)


def swap(parts: Path):
    shutil.copy(parts / "chunk-000001.npz", parts / "chunk-000000.npz")


def swap_and_forge_checksum(parts: Path):
    swap(parts)
    lines = (parts / JOURNAL).read_text().splitlines()
    digest = lines[1].split()[0]  # chunk 1's checksum, now also true of chunk 0's file
    (parts / JOURNAL).write_text("\n".join([*lines, f"{digest}  chunk-000000.npz", ""]))


def truncate(parts: Path):
    path = parts / "chunk-000000.npz"
    path.write_bytes(path.read_bytes()[:200])


@pytest.mark.parametrize(
    "damage,reason",
    [
        (swap, "its SHA-256 differs from the one in checksums.sha256"),
        (swap_and_forge_checksum, r"holds points \[1, 1, 2\], chunk 0 is points 0-0"),
        (truncate, "its SHA-256 differs"),
        (lambda p: (p / "chunk-000000.npz").write_bytes(b""), "its SHA-256 differs"),
        (lambda p: (p / JOURNAL).unlink(), "no checksum recorded in checksums.sha256"),
        (
            lambda p: (p / JOURNAL).write_text("garbage line\n"),
            "no checksum recorded",
        ),
    ],
)
def test_damaged_chunks_are_recomputed_with_a_warning(
    tmp_path, client, reference, caplog, damage, reason
):
    store = tmp_path / "maps.nc"
    parts = write_parts(store, chunks=(0, 1)).parts
    damage(parts)
    xr.testing.assert_identical(clean(run(store, client)), reference)
    text = warnings_of(caplog)
    assert "recomputing" in text and "chunk-000000.npz" in text
    assert re.search(reason, text), text
    assert not parts.exists()


def test_foreign_chunk_file_with_its_own_checksum_is_not_reused(
    tmp_path, client, reference, caplog
):
    """A chunk of another spec, journal line and all, copied into this sweep's folder."""
    store, foreign = tmp_path / "maps.nc", tmp_path / "other.nc"
    parts = write_parts(store, chunks=(1,)).parts
    other = write_parts(foreign, OTHER, chunks=(0,)).parts
    shutil.copy(other / "chunk-000000.npz", parts)
    with open(parts / JOURNAL, "a") as journal:
        journal.write((other / JOURNAL).read_text())
    xr.testing.assert_identical(clean(run(store, client)), reference)
    assert "chunk-000000.npz (made by another spec" in warnings_of(caplog)


def test_files_the_sweep_did_not_write_are_left_alone(tmp_path, client, reference, caplog):
    store = tmp_path / "maps.nc"
    parts = write_parts(store, chunks=(0,)).parts
    (parts / "notes.txt").write_text("mine")
    (parts / "chunk-000099.npz").write_text("not a chunk of this grid")
    xr.testing.assert_identical(clean(run(store, client)), reference)
    text = warnings_of(caplog)
    assert "holds 1 file(s) this sweep did not write, left alone: notes.txt" in text
    assert "chunk-000099.npz (this sweep has chunks 0-2)" in text
    assert [p.name for p in parts.iterdir()] == ["notes.txt"]
    assert (parts / "notes.txt").read_text() == "mine"


def test_parts_that_is_a_file_and_a_fifo_store_are_refused(tmp_path, client):
    store = tmp_path / "maps.nc"
    parts_of(store).write_text("")
    with pytest.raises(ValueError, match=r"maps.nc.parts' exists and is not a folder"):
        run(store, client)
    fifo = tmp_path / "fifo.nc"
    os.mkfifo(fifo)
    start = time.perf_counter()
    with pytest.raises(ValueError, match=r"fifo.nc' exists and is not a regular file"):
        run(fifo, client)
    assert time.perf_counter() - start < 5  # opening the FIFO would block for ever


# --- locks ------------------------------------------------------------------------------

HOLD_LOCK = """
import sys, time
from filelock import FileLock
lock = FileLock(sys.argv[1], timeout=0)
lock.acquire()
print("locked", flush=True)
time.sleep(60)
"""


def test_a_store_locked_by_another_process_is_refused_until_it_dies(tmp_path, client, reference):
    store = tmp_path / "maps.nc"
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD_LOCK, str(store) + ".lock"], stdout=subprocess.PIPE, text=True
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(sweep.SweepError, match=r"maps.nc' is in use by another sweep"):
            run(store, client)
        assert not store.exists() and not parts_of(store).exists()
    finally:
        holder.kill()  # SIGKILL: the OS releases the lock with the process
        holder.wait()
    xr.testing.assert_identical(clean(run(store, client)), reference)


# ω = 5 takes about 3 s (one lane, 1.5e7 steps); the other three points a few ms each
SLOW_TOML = """[grid]
omega = [5.0, 50.0, 60.0, 70.0]
m = [1.0]
[numerics]
dt = 1e-6
transient_periods = 8
max_transient_periods = 8
record_periods = 4
"""
LONG_POINT_SECONDS = 2.5  # at least (measured 3.1 s here)


def cli(*args, **kw):
    return subprocess.Popen(
        [sys.executable, "-m", "sweep", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=sigint_default,
        **kw,
    )


@pytest.fixture(scope="module")
def slow(tmp_path_factory, client):
    """A grid with one long point, and its clean result."""
    folder = tmp_path_factory.mktemp("slow")
    toml = folder / "slow.toml"
    toml.write_text(SLOW_TOML)
    start = time.perf_counter()
    ref = clean(sweep.run(*grid_file.load_toml(toml), store=folder / "ref.nc", scheduler=client))
    assert time.perf_counter() - start > LONG_POINT_SECONDS
    return toml, ref


def wait_for(predicate, seconds=60.0):
    deadline = time.time() + seconds
    while time.time() < deadline:
        if predicate():
            return True
        time.sleep(0.02)
    return False


def test_two_identical_sweeps_on_one_store(tmp_path, slow):
    """One from the shell, one from Python, at once: the second is refused, the first
    finishes with the clean result."""
    toml, ref = slow
    out = tmp_path / "s.nc"
    first = cli("run", toml, "--out", out, "--chunk-size", 1, "--no-progress", "--no-figures")
    assert wait_for(lambda: (parts_of(out) / MANIFEST).exists())
    with pytest.raises(sweep.SweepError, match=r"s.nc' is in use by another sweep"):
        sweep.run(*grid_file.load_toml(toml), store=out, chunk_size=1)
    _, err = first.communicate(timeout=120)
    assert first.returncode == 0, err
    with xr.open_dataset(out) as ds:
        xr.testing.assert_identical(clean(ds), ref)


# --- write failures: disk full, permissions, the netCDF library --------------------------


@pytest.mark.parametrize(
    "error,reason",
    [
        (OSError(errno.ENOSPC, os.strerror(errno.ENOSPC)), "No space left on device"),
        (PermissionError(errno.EACCES, os.strerror(errno.EACCES)), "Permission denied"),
    ],
)
def test_a_write_failure_names_the_path_and_keeps_the_finished(
    tmp_path, client, reference, monkeypatch, error, reason
):
    store = tmp_path / "maps.nc"
    real = ChunkStore.write_chunk
    calls = []

    def failing(self, i, result):
        calls.append(i)
        if len(calls) == 3:
            error.filename = str(self.chunk_path(i))
            raise error
        real(self, i, result)

    monkeypatch.setattr(ChunkStore, "write_chunk", failing)
    with pytest.raises(sweep.SweepError) as info:
        run(store, client)
    message = str(info.value)
    assert f"cannot write '{parts_of(store)}/chunk-00000" in message and reason in message
    assert "The 2 of 3 chunks finished so far are kept" in message
    assert "rerun the same sweep to resume" in message
    assert len(list(parts_of(store).glob("chunk-*.npz"))) == 2 and not store.exists()
    monkeypatch.setattr(ChunkStore, "write_chunk", real)
    xr.testing.assert_identical(clean(run(store, client)), reference)


def test_a_netcdf_write_failure_is_a_message(tmp_path, client, reference, monkeypatch):
    store = tmp_path / "maps.nc"
    real = MapsWriter.add

    def failing(self, start, stop, result):
        if start == 1:
            raise RuntimeError("NetCDF: HDF error")
        real(self, start, stop, result)

    monkeypatch.setattr(MapsWriter, "add", failing)
    with pytest.raises(sweep.SweepError, match=r"cannot write .*maps.nc.*NetCDF: HDF error"):
        run(store, client)
    assert not list(parts_of(store).glob("*.tmp"))  # the half-written file is gone
    monkeypatch.setattr(MapsWriter, "add", real)
    xr.testing.assert_identical(clean(run(store, client)), reference)


# --- schedulers that do not answer ----------------------------------------------------------


def test_the_local_cluster_listens_on_loopback_only():
    """The in-process cluster's scheduler and worker HTTP servers (dask starts them even
    without a dashboard) bound to 127.0.0.1 at free ports: dask's default :8787 listened on
    every interface and printed "Port 8787 is already in use" beside any other sweep."""
    import psutil

    with socket.socket() as other:  # a sweep already holding dask's default port
        other.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            other.bind(("127.0.0.1", 8787))
            other.listen()
        except OSError:
            pass  # another process holds it already: the same case
        with local_client(1):
            listening = [
                c.laddr for c in psutil.Process().net_connections(kind="inet")
                if c.status == psutil.CONN_LISTEN and c.laddr.port != 8787
            ]  # fmt: skip
    assert len(listening) >= 1
    assert {address.ip for address in listening} <= {"127.0.0.1", "::1"}, listening


def test_closed_port(tmp_path):
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    sock.close()
    with pytest.raises(
        sweep.SweepError,
        match=rf"cannot reach the dask scheduler at tcp://127.0.0.1:{port}: Connection refused",
    ):
        sweep.run(
            GRID,
            numerics=NUMERICS,
            store=tmp_path / "x.nc",
            scheduler=f"tcp://127.0.0.1:{port}",
            timeout=2,
        )
    assert not list(tmp_path.iterdir())  # nothing was started


def test_silent_listener_times_out(tmp_path):
    """A port that accepts a connection and never speaks: dask's Client waits for ever."""
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(8)
    address = f"tcp://127.0.0.1:{sock.getsockname()[1]}"
    start = time.perf_counter()
    with pytest.raises(
        sweep.SweepError,
        match=rf"{address} accepted a connection but did not answer as a dask scheduler within 1 s",
    ):
        sweep.run(GRID, numerics=NUMERICS, store=tmp_path / "x.nc", scheduler=address, timeout=1)
    assert time.perf_counter() - start < 5
    sock.close()
    assert not list(tmp_path.iterdir())


def test_http_server_is_not_a_scheduler(tmp_path):
    import http.server

    server = http.server.HTTPServer(("127.0.0.1", 0), http.server.BaseHTTPRequestHandler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    address = f"tcp://127.0.0.1:{server.server_address[1]}"
    try:
        with pytest.raises(
            sweep.SweepError,
            match=rf"{address} (answered, but not as|accepted a connection but did not "
            r"answer as) a dask scheduler",
        ):
            sweep.run(
                GRID, numerics=NUMERICS, store=tmp_path / "x.nc", scheduler=address, timeout=1
            )
    finally:
        server.shutdown()


def test_scheduler_without_workers(tmp_path):
    from distributed import Client, LocalCluster

    with LocalCluster(
        n_workers=0, processes=False, protocol="tcp", dashboard_address=None
    ) as cluster:
        address = cluster.scheduler_address
        with pytest.raises(
            sweep.SweepError,
            match=rf"the dask scheduler at {address} has no workers \(waited 1 s\)",
        ):
            sweep.run(
                GRID, numerics=NUMERICS, store=tmp_path / "x.nc", scheduler=address, timeout=1
            )
        with Client(cluster) as client, pytest.raises(sweep.SweepError, match=r"has no workers"):
            sweep.run(GRID, numerics=NUMERICS, store=tmp_path / "y.nc", scheduler=client, timeout=1)


def test_bad_address_and_timeout_are_refused(tmp_path):
    with pytest.raises(
        ValueError,
        match=r"scheduler must be a dask.distributed address such as tcp://host:8786, "
        r"got 'localhost'",
    ):
        sweep.run(GRID, numerics=NUMERICS, store=tmp_path / "x.nc", scheduler="localhost")
    with pytest.raises(ValueError, match=r"timeout must be a number of seconds > 0, got 0"):
        sweep.run(GRID, numerics=NUMERICS, store=tmp_path / "x.nc", timeout=0)


def test_killed_workers_are_recovered(tmp_path, slow):
    """Both worker processes killed while the long point runs: dask reruns the lost tasks
    on the restarted workers and the file equals a clean run's."""
    from distributed import Client, LocalCluster

    toml, ref = slow
    out = tmp_path / "k.nc"
    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        pids = list(client.run(os.getpid).values())

        def kill_when_a_chunk_is_done():
            if wait_for(lambda: any(parts_of(out).glob("chunk-*.npz"))):
                for pid in pids:
                    os.kill(pid, signal.SIGKILL)

        killer = threading.Thread(target=kill_when_a_chunk_is_done)
        killer.start()
        ds = sweep.run(*grid_file.load_toml(toml), store=out, scheduler=client, chunk_size=1)
        killer.join()
        assert set(client.run(os.getpid).values()).isdisjoint(pids)  # both were replaced
    xr.testing.assert_identical(clean(ds), ref)


def test_failed_chunks_make_the_cli_exit_3(tmp_path, monkeypatch, capsys):
    real = dispatch.compute_chunk
    monkeypatch.setattr(dispatch, "compute_chunk", failing_first_chunk(real))
    toml = tmp_path / "g.toml"
    toml.write_text(
        "[grid]\nomega = [40.0, 60.0]\n[numerics]\ntransient_periods = 2\nrecord_periods = 2\n"
    )
    with pytest.warns(RuntimeWarning, match=r"1 of 2 chunk\(s\) failed"):
        code = main(
            [
                "run",
                str(toml),
                "--out",
                str(tmp_path / "f.nc"),
                "--chunk-size",
                "1",
                "--no-figures",
                "--no-progress",
            ]
        )
    assert code == 3
    assert "1 chunk(s) failed (status task_failed in" in capsys.readouterr().err


# --- limits, and extreme values -----------------------------------------------------------


@pytest.mark.parametrize(
    "grid,numerics,continuation,match",
    [
        ({"omega": [10.0]}, {"scheme": ["monolithic"]}, None,
         r"scheme must be one of \['monolithic', 'staggered'\], got \['monolithic'\]"),
        ({"omega": [10.0, 11.0]}, None, {"axis": ["omega"]},
         r"continuation axis must be one of the grid's axes .* got \['omega'\]"),
        ({"omega": [10.0, 11.0]}, None, {"axis": "omega", "direction": ["up"]},
         r"continuation direction must be one of \['both', 'down', 'up'\], got \['up'\]"),
        ({"omega": {"start": 1.0, "stop": 2.0, "num": 10**400}}, None, None,
         r"num must be an integer from 1 to 2\*\*63 - 1 .* got an integer of 401 digits"),
        ({"omega": {"start": 10.0, "stop": 5.0, "num": 1}}, None, None,
         r"a table with num = 1 is the one value start = stop, got start = 10.0, stop = 5.0"),
    ],
)  # fmt: skip
def test_a_list_or_a_huge_count_where_a_name_or_number_belongs(
    tmp_path, grid, numerics, continuation, match
):
    """a list where a string belongs was a TypeError (unhashable), num = 10**400
    an OverflowError, and {start = 10, stop = 5, num = 1} ran with its stop ignored."""
    with pytest.raises(ValueError, match=match):
        sweep.run(grid, {}, numerics, store=tmp_path / "x.nc", continuation=continuation)
    with pytest.raises(ValueError, match=r"scheme must be one of .* got \['monolithic'\]"):
        sweep.simulate(scheme=["monolithic"])
    assert not (tmp_path / "x.nc").exists()


def test_a_drive_period_longer_than_the_run(warm_simulate):
    """ω 1e-14 (a period of 6e14) or T 1e-300 made the renormalisation interval
    overflow int64 in Numba (a TypingError); the run has no renormalisation in it."""
    slow = warm_simulate(omega=1e-14, T=0.01, lyapunov_count=1)
    assert slow.attrs["status"] == 0 and slow.attrs["steps"] == 1000
    assert warm_simulate(T=1e-300, output_dt=1e-300).attrs["steps"] == 1


def test_a_billion_point_grid_is_refused_at_once(tmp_path):
    grid = {a: {"start": 1.0, "stop": 100.0, "num": 1000} for a in ("omega", "m", "kappa")}
    start = time.perf_counter()
    with pytest.raises(limits.LimitError) as info:
        sweep.run(grid, store=tmp_path / "x.nc")
    assert time.perf_counter() - start < 15  # 1.3 s idle here: the estimate, not the sweep
    message = str(info.value)
    assert "this sweep (1e9 points, 6.07 TiB of file, 7.45 GiB of maps in memory" in message
    assert "exceeds max_points = 1e7 (estimated 1e9)" in message
    assert "limits={'max_points': 1e9" in message and "--limit max_points=1e9" in message
    assert not list(tmp_path.iterdir())


def test_an_axis_of_2_63_values_is_refused_without_allocating(tmp_path):
    grid = {"omega": {"start": 5.0, "stop": 120.0, "num": 2**63 - 1}}
    with pytest.raises(limits.LimitError, match=r"9.22e18 points"):
        sweep.run(grid, store=tmp_path / "x.nc")


def test_the_estimate_is_the_kernels_step_count():
    import kernels

    numerics = dict(NUMERICS, dt=1e-4, max_contact_resolution=0.05)
    grid = {"omega": [7.0, 40.0, 95.0], "m": [0.01, 1.0], "kappa": [1e3, 1e6, 1e9]}
    spec = make_spec(grid, {}, numerics)
    points = spec.points(0, spec.n_points)
    nm = spec.numerics
    periods = nm.max_transient_periods + nm.record_periods  # the worst case
    exact = kernels.total_steps(points, nm.dt, nm.samples_per_period, nm.M, 0.05, periods)
    assert spec.estimate.point_steps == exact.sum()
    assert spec.estimate.longest_steps == exact.max()


@pytest.mark.parametrize(
    "grid,numerics,match",
    [
        ({"omega": [1e-4]}, {}, r"exceeds max_steps_per_point = 1e9 \(estimated 1.51e11\)"),
        (
            {"omega": [10.0]},
            {"dt": 1e-300},
            r"longest point needs 1.51e302 time steps, more than the kernels can count "
            r"exactly \(2\^53",
        ),
        (
            {"omega": [10.0], "kappa": [1e300]},
            {"max_contact_resolution": 0.1},
            r"more than the kernels can count exactly",
        ),
    ],
)
def test_step_counts_beyond_the_limits_are_refused(tmp_path, grid, numerics, match):
    with pytest.raises(limits.LimitError, match=match):
        sweep.run(grid, numerics=numerics, store=tmp_path / "x.nc")
    with pytest.raises(limits.LimitError):
        make_spec(
            grid, {}, numerics, limits.NO_LIMITS if "2^53" in match or "count" in match else None
        )


def test_a_raised_limit_lets_the_sweep_run(tmp_path, client, reference):
    with pytest.raises(limits.LimitError, match=r"exceeds max_points = 2 \(estimated 3\)"):
        run(tmp_path / "x.nc", client, limits={"max_points": 2})
    ds = run(tmp_path / "x.nc", client, limits={"max_points": 3, "max_memory": math.inf})
    xr.testing.assert_identical(clean(ds), reference)
    with pytest.raises(ValueError, match=r"unknown limit name\(s\) \['max_pts'\]"):
        run(tmp_path / "y.nc", client, limits={"max_pts": 3})
    with pytest.raises(ValueError, match=r"limit max_points must be a number > 0"):
        run(tmp_path / "y.nc", client, limits={"max_points": -1})


def test_time_step_never_exceeds_dt_at_extreme_inputs():
    """Δt_p ≤ dt (and ≤ the contact cap), with whole steps, at the edges of the inputs."""
    cases = [
        (
            {"omega": [1e4, 1e6], "m": [1e-300, 1e300], "kappa": [1e-300, 1e300]},
            {"dt": 1.0, "max_contact_resolution": 0.0},
        ),
        ({"omega": [1e3], "kappa": [1e8]}, {"dt": 1.0, "max_contact_resolution": 1.0}),
    ]
    for grid, numerics in cases:
        spec = make_spec(grid, {}, dict(NUMERICS, **numerics), limits.NO_LIMITS)
        points = spec.points(0, spec.n_points)
        out = compute_points(spec, points)
        dt = out["time_step"]
        assert (dt > 0).all() and (dt <= spec.numerics.dt).all(), (grid, dt)
        steps = 2 * math.pi / points[:, 0] / dt
        np.testing.assert_allclose(steps, np.round(steps), rtol=1e-12)
        if numerics.get("max_contact_resolution"):
            assert (out["contact_resolution"] <= 1.0 + 1e-12).all()


@pytest.mark.parametrize("kappa", [1e25, 1e30, 1e100, 1e300])
def test_stops_hold_at_any_stiffness(warm_simulate, kappa):
    """Before numerics §5's stable form, κ = 1e25 ignored the stops (tip 5.1 through a gap of
    0.1) with status ok, and κ ≥ 1e30 blew up. The rigid limit: the gap is never passed."""
    kw = dict(omega=10.0, E=0.2, m=1.0, d=0.01, T=1.0, dt=1e-4, energy=False)
    with pytest.warns(RuntimeWarning, match=r"contact is under-resolved"):
        rigid = warm_simulate(kappa=1e20, **kw)
    with pytest.warns(RuntimeWarning, match=r"contact is under-resolved"):
        ds = warm_simulate(kappa=kappa, **kw)
    gap = np.abs(ds.tip.values - ds.slider.values).max()
    assert 0.1 <= gap <= 0.1 + 1e-15 and int(ds.n_impacts) > 10
    assert float(ds.max_penetration) < 1e-20
    assert abs(float(abs(ds.tip).max()) - float(abs(rigid.tip).max())) < 2e-3


def test_sweep_flags_an_infinitely_stiff_stop_as_under_resolved_not_ok():
    spec = make_spec(
        {"omega": [10.0], "kappa": [1e12, 1e300], "d": [0.01]},
        {},
        dict(NUMERICS, dt=1e-4, max_contact_resolution=0.0),  # the cap off: Δt_p = 1e-4
    )
    out = compute_points(spec, spec.points(0, 2))
    assert list(out["status"]) == [status.UNDER_RESOLVED] * 2
    assert (out["max_penetration"] < 0.1).all()
    assert abs(out["tip_amplitude"][1] - out["tip_amplitude"][0]) < 1e-2


def test_one_contact_resolution_threshold_for_flag_warning_cap_and_long_name(warm_simulate):
    """numerics §8's 0.1, once: the default cap keeps Δt_p·√(κ(2/h + 1/m)) at or below it, a
    point with impacts beyond it is flagged (cap off), one just inside it is not; simulate
    warns beyond it only; the long name states it."""
    from kernels.containers import RESOLVED_CONTACT
    from sweep.variables.maps import MAP_VARIABLES

    assert RESOLVED_CONTACT == 0.1
    grid = {"omega": [60.0], "m": [1.0], "kappa": [1e5], "d": [0.01]}
    # contact frequency √(1e5·(50 + 1)) = 2258.3: 0.1 at Δt = 4.428e-5
    capped = make_spec(grid, {}, dict(NUMERICS, dt=1e-4))
    out = compute_points(capped, capped.points(0, 1))
    assert 0.099 < out["contact_resolution"][0] <= 0.1 and out["impacts_per_period"][0] > 0
    assert out["status"][0] == status.OK
    for dt, code in ((4.6e-5, status.UNDER_RESOLVED), (4.3e-5, status.OK)):
        spec = make_spec(grid, {}, dict(NUMERICS, dt=dt, max_contact_resolution=0.0))
        out = compute_points(spec, spec.points(0, 1))
        assert out["impacts_per_period"][0] > 0
        assert out["status"][0] == code, (dt, out["contact_resolution"][0])
    kw = dict(omega=60.0, m=1.0, kappa=1e5, d=0.01, T=0.01, output_dt=1e-3, energy=False)
    with pytest.warns(RuntimeWarning, match=r"= 0\.103 > 0\.1 \(numerics §8\)"):
        warm_simulate(dt=4.6e-5, **kw)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warm_simulate(dt=4.3e-5, **kw)
    assert "resolved up to 0.1 (numerics §8)" in MAP_VARIABLES["contact_resolution"].long_name


def test_a_refusal_caused_by_the_contact_cap_says_so():
    """κ = 1e12 at the default cap needs Δt_p = 0.1/√(1e12·51) = 1.4e-8: the refusal names
    the cap and how to turn it off, and a sweep the cap does not bind on does not."""
    with pytest.raises(
        limits.LimitError,
        match=r"its Δt_p = 1\.4e-8 is set by max_contact_resolution = 0\.1, numerics §8; 0 turns",
    ):
        sweep.run({"omega": [10.0], "kappa": [1e12]}, store="unused.nc")
    with pytest.raises(limits.LimitError) as refused:
        sweep.run({"omega": [10.0]}, store="unused.nc", limits={"max_steps_per_point": 10})
    assert "max_contact_resolution" not in str(refused.value)


def test_simulate_limits(warm_simulate):
    with pytest.raises(
        limits.LimitError, match=r"simulate\(T=1000000000.0, dt=1e-05\) \(1e14 steps ≈ 193 days"
    ):
        warm_simulate(T=1e9)
    with pytest.raises(limits.LimitError, match=r"needs 1e297 time steps, more than the kernel"):
        warm_simulate(T=1e-3, dt=1e-300, output_dt=1e-3, limits=limits.NO_LIMITS)
    with pytest.raises(limits.LimitError, match=r"max_memory = 8 GiB"):
        warm_simulate(M=10**9)
    ds = warm_simulate(T=0.01, dt=1e-5, limits={"max_steps_per_point": 1000})
    assert ds.attrs["steps"] == 1000


def test_simulate_in_slices_is_bitwise_one_call(warm_simulate, monkeypatch):
    module = sys.modules["sweep.single_run.kernel_loop"]  # the slices of simulate's kernel loop

    kw = dict(omega=30.0, m=0.1, kappa=1e5, d=0.001, T=0.05, dt=1e-5, output_dt=1e-4)
    whole = warm_simulate(**kw, snapshots=True)
    monkeypatch.setattr(module, "SLICE_STEPS", 7)  # samples 10 steps apart: split in between
    sliced = warm_simulate(**kw, snapshots=True)

    def untimed(ds):  # the runs may straddle a second of the clock in their provenance
        return ds.drop_attrs(deep=False).assign_attrs(
            {k: v for k, v in ds.attrs.items() if k not in ("history", "date_created")}
        )

    xr.testing.assert_identical(untimed(whole), untimed(sliced))
    monkeypatch.setattr(module, "SLICE_STEPS", 30)  # three samples a slice
    xr.testing.assert_identical(untimed(whole), untimed(warm_simulate(**kw, snapshots=True)))


# --- interrupts ---------------------------------------------------------------------------


def interrupt_after(seconds):
    main_thread = threading.main_thread().ident
    timer = threading.Timer(seconds, signal.pthread_kill, (main_thread, signal.SIGINT))
    timer.start()
    return timer


def test_ctrl_c_stops_simulate_at_once(warm_simulate, terminal_sigint):
    interrupt_after(0.5)
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        warm_simulate(T=1000.0, dt=1e-5, output_dt=0.01, energy=False)  # 1e8 steps, ~20 s
    # 0.5 s idle: ten times that, and a run that would take four times longer again
    assert time.perf_counter() - start < 5.0


def test_ctrl_c_stops_a_sweep_at_once_and_it_resumes(tmp_path, slow):
    """Ctrl-C while the long point runs: the sweep stops without waiting for its kernel,
    keeps the chunks that finished, and resumes to the clean result."""
    toml, ref = slow
    out = tmp_path / "i.nc"
    args = ("run", toml, "--out", out, "--chunk-size", 1, "--no-progress", "--no-figures")
    proc = cli(*args)
    assert wait_for(lambda: len(list(parts_of(out).glob("chunk-*.npz"))) >= 3)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    # no wall-clock bound (it failed under load at 1.5 s, the idle time ~1 s): a sweep that
    # waited for the long point would have written its chunk, 4 of 4, and exited 0
    assert proc.returncode == 130, err
    assert "interrupted. The 3 of 4 chunks finished so far are kept in" in err
    assert err.rstrip().endswith("interrupted")
    assert len(list(parts_of(out).glob("chunk-*.npz"))) == 3 and not out.exists()
    resumed = cli(*args)
    _, err = resumed.communicate(timeout=120)
    assert resumed.returncode == 0, err
    assert f"resuming {out}: 3 of 4 chunks already done" in err
    with xr.open_dataset(out) as ds:
        xr.testing.assert_identical(clean(ds), ref)


# --- the command line ----------------------------------------------------------------------


def test_cli_user_errors_are_messages(tmp_path, capsys, warm_simulate):
    quick = ["--T", "0.01", "--dt", "1e-4", "--output_dt", "1e-3", "--out", tmp_path / "r.nc"]
    assert exits(["simulate", "--alpha", "-1e-2", *quick], capsys)[0] == 0
    code, err = exits(["simulate", "--alpha", "-1E+0", *quick], capsys)
    assert (
        code == 2
        and "alpha must be in [-1/3, 0] (HHT-α is unconditionally stable there), got -1.0" in err
    )
    code, err = exits(["simulate", "--x0", "-inf", *quick], capsys)
    assert code == 2 and "x0 must be finite, got -inf" in err
    code, err = exits(["simulate", "--E", "1e300", "--T", "2", "--dt", "1e-4"], capsys)
    assert code == 1 and "non_finite_state (status 1): the state became NaN or infinite" in err
    code, err = exits(["simulate", "--T", "1e9", "--out", tmp_path / "r.nc"], capsys)
    assert (
        code == 2
        and "exceeds max_steps_per_point" in err
        and "--limit max_steps_per_point=1e14" in err
    )
    toml = tmp_path / "g.toml"
    toml.write_text("[grid]\nomega = [40.0]\nfixed = [1, 2]\n")  # a key of [grid]
    code, err = exits(["run", toml, "--out", tmp_path / "m.nc"], capsys)
    assert code == 2 and "unknown grid axis name(s) ['fixed']" in err
    toml.write_text("fixed = [1, 2]\n[grid]\nomega = [40.0]\n")  # a top-level key
    code, err = exits(["run", toml, "--out", tmp_path / "m.nc"], capsys)
    assert code == 2
    assert "fixed must be a table ([fixed] with name = value lines), got [1, 2]" in err
    code, err = exits(["run", "--chunk-size", "0", "--out", tmp_path / "m.nc"], capsys)
    assert code == 2 and "chunk_size must be an integer >= 1, got 0" in err
    code, err = exits(["run", "--limit", "max_points", "--out", tmp_path / "m.nc"], capsys)
    assert code == 2 and "--limit takes name=value" in err


def test_cli_plot_errors_are_messages(tmp_path, capsys, client):
    store = tmp_path / "maps.nc"
    run(store, client).close()
    broken = tmp_path / "broken.nc"
    broken.write_bytes(store.read_bytes()[:1000])
    code, err = exits(["plot", broken], capsys)
    assert code == 2 and f"store '{broken}' is not a readable netCDF file" in err
    existing = tmp_path / "figure.png"
    existing.write_text("")
    code, err = exits(["plot", store, "--out", existing], capsys)
    assert code == 2 and f"--out must be a folder for the figures, got the file '{existing}'" in err


def test_a_full_disk_at_resume_counts_the_chunks_kept(tmp_path, client, reference, monkeypatch):
    """The disk fills before the kept chunks are read again (creating the netCDF file):
    the message still counts them, and a later resume reuses them."""
    store = tmp_path / "maps.nc"
    write_parts(store, chunks=(0, 2))

    def full(self, path, spec):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    real = MapsWriter.__init__
    monkeypatch.setattr(MapsWriter, "__init__", full)
    with pytest.raises(sweep.SweepError, match=r"No space left on device. The 2 of 3 chunks"):
        run(store, client)
    monkeypatch.setattr(MapsWriter, "__init__", real)
    xr.testing.assert_identical(clean(run(store, client)), reference)


def test_simulate_out_keeps_the_rules_of_a_store(tmp_path, capsys, warm_simulate):
    """simulate --out onto a finished sweep store exited 0 and replaced the sweep
    with one run's file, and onto a FIFO or a device replaced the node with a file."""
    store = tmp_path / "maps.nc"
    numerics = {"transient_periods": 2, "max_transient_periods": 2, "record_periods": 2}
    sweep.run({"omega": [30.0]}, {}, numerics, store=store, progress=False)
    before = store.read_bytes()
    quick = ["--T", "0.01", "--dt", "1e-4", "--output_dt", "1e-3"]
    code, err = exits(["simulate", *quick, "--out", store], capsys)
    assert code == 2 and "is a sweep's store (spec hash" in err and "--overwrite" in err
    code, err = exits(["simulate", "--from", store, "--at", "omega=30", "--out", store], capsys)
    assert code == 2 and "is a sweep's store" in err
    assert store.read_bytes() == before
    unfinished = tmp_path / "half.nc"
    (tmp_path / "half.nc.parts").mkdir()
    code, err = exits(["simulate", *quick, "--out", unfinished], capsys)
    assert code == 2 and "has a sweep's parts folder beside it" in err
    fifo = tmp_path / "pipe.nc"
    os.mkfifo(fifo)
    code, err = exits(["simulate", *quick, "--out", fifo], capsys)
    assert code == 2 and "exists and is not a regular file (a FIFO" in err
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    code, err = exits(["simulate", *quick, "--out", "/dev/null"], capsys)
    assert code == 2 and "'/dev/null' exists and is not a regular file" in err
    assert exits(["simulate", *quick, "--out", store, "--overwrite"], capsys)[0] == 0
    with xr.open_dataset(store) as ds:
        assert "spec_hash" not in ds.attrs  # replaced, as asked
