"""``sweep.run``: map the chunk kernel over a grid on dask, persist, consolidate."""

from __future__ import annotations

import logging
import math
import os
import shutil
import sys
import time
import uuid
import warnings
from contextlib import contextmanager
from functools import partial
from numbers import Integral, Real
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr

from kernels import new_flag, status
from sweep import limits as limits_mod
from sweep.basins import write_basins
from sweep.code import FOLDER, code_hash
from sweep.compute import CODE_KEY, compute_chunk
from sweep.errors import SweepError
from sweep.grid import SweepSpec, make_spec
from sweep.io import (
    atomic_path,
    call_text,
    check_writable,
    history_line,
    provenance,
    store_lock,
    writing,
)
from sweep.limits import check_limits
from sweep.parts import ChunkStore, check_store_path, parts_of, read_manifest, remove_parts
from sweep.reductions import resonance_maps
from sweep.scheduler import dask_client, identify, total_threads
from sweep.simulate import held_interrupts
from sweep.store import MapsWriter, failed_chunk

log = logging.getLogger("sweep")


def finished_store(path: Path) -> tuple[str | None, int]:
    """(spec_hash, failed_chunks) of a finished sweep file; (None, 0) if it is not one."""
    try:
        with netCDF4.Dataset(path) as nc:
            return getattr(nc, "spec_hash", None), int(getattr(nc, "failed_chunks", 0))
    except (OSError, RuntimeError, ValueError):
        return None, 0


def _file_code_hash(path: Path) -> str | None:
    """The ``code_hash`` a finished sweep file records (None for a file without one)."""
    try:
        with netCDF4.Dataset(path) as nc:
            value = getattr(nc, "code_hash", None)
    except (OSError, RuntimeError, ValueError):
        return None
    return value if isinstance(value, str) else None


def _progress_bar(total: int, initial: int, enabled: bool):
    from tqdm.auto import tqdm

    return tqdm(
        total=total,
        initial=initial,
        unit="pt",
        desc="sweep",
        disable=not enabled,
        smoothing=0.1,
        mininterval=0.5 if sys.stderr.isatty() else 10.0,
    )


class _KeptChunks:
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
def _writing(what: Path, kept: _KeptChunks | None = None):
    """``io.writing`` for the store: a failure says what is kept and how to resume. HDF5's
    failed writes reach here as RuntimeError from netCDF4 (disk full in the file itself)."""
    resume = "then rerun the same sweep to resume"

    def so_far() -> str:  # counted at the failure: the count at the block's start said
        # "the 0 of 100 chunks" of a disk that filled once all 100 were kept (issue 19)
        return f" {kept.kept_message()};" if kept is not None else ""

    with writing(what, lambda: f"{so_far()} free some space or fix the permissions, {resume}"):
        try:
            yield
        except RuntimeError as err:
            if isinstance(err, SweepError):
                raise
            raise SweepError(
                f"cannot write {str(what)!r}: {err}{_free_space(what)}.{so_far()} check the disk "
                f"(space, permissions), {resume}"
            ) from None


# below this much free space an HDF5 write failure is most likely the disk being full
NEARLY_FULL = 16 * 2**20


def _free_space(what: Path) -> str:
    """ ", the disk holding it has only … free" where that explains HDF5's bare "NetCDF: HDF
    error" (a full disk reaches netCDF4 as that, without ENOSPC: issue 19 rerun)."""
    try:
        free = shutil.disk_usage(what.parent if str(what.parent) else ".").free
    except OSError:
        return ""
    if free >= NEARLY_FULL:
        return ""
    return f" (the disk holding it has only {limits_mod.format_bytes(free)} free: most likely full)"


# what a sweep writes beside its store (parts.parts_of, io.lock_of): the store's name with
# each suffix must fit the file system's NAME_MAX
STORE_BESIDE = {".parts": "its parts folder", ".lock": "its lock file"}


# the cold compile of the default sweep's kernels, measured (README, Quick start)
FIRST_COMPILE = "45 s"


def _warm_kernels(spec: SweepSpec) -> float:
    """Compile the kernels once, or load them from Numba's cache, and say which; then
    measure this machine's speed for the sweep's numerics (``compute.measure_rate``).
    Returns the point-steps per second of one core."""
    from sweep.compute import measure_rate, warm_kernels
    from sweep.warmup import on_disk

    tangents = spec.numerics["lyapunov_count"] > 0
    if not on_disk(tangents):
        log.info(
            "compiling the Numba kernels for this machine: once, about %s on a 2-core machine "
            "(README, Quick start); later runs load them from the disk cache",
            FIRST_COMPILE,
        )
    seconds, cached = warm_kernels(int(tangents))
    log.info(
        "kernels %s in %.1f s",
        "loaded from Numba's on-disk cache"
        if cached
        else "compiled (cached on disk for the next run)",
        seconds,
    )
    return measure_rate(spec)


def _log_expected(spec: SweepSpec, new_points: int, rate: float, threads: int) -> None:
    """The sweep's expected time at this machine's measured ``rate`` on ``threads`` cores:
    the estimate's point-steps over the rate a sample of the grid's own points took for
    theirs (``compute.measure_rate``): the default sweep expected 7.6 and 8.4 s, took 8.2 and
    8.9 s (README, Limits)."""
    steps = spec.estimate.point_steps * new_points / spec.n_points
    seconds = steps / rate / max(1, min(threads, new_points))
    log.info(
        "expected ≈ %s on %d core%s at this machine's %s point-steps/s a core (measured just now)",
        limits_mod.format_seconds(seconds),
        threads,
        "" if threads == 1 else "s",
        limits_mod.format_number(rate),
    )


# beyond this many chunks the submission order is left as it is: the tail of a long queue
# is a small part of its time, and estimating every chunk would cost a pass over the grid
MAX_ORDERED_CHUNKS = 20_000


def longest_first(spec: SweepSpec, chunks: ChunkStore, todo: list[int]) -> list[int]:
    """The chunks ``todo`` in decreasing estimated cost, so that the last tasks are short
    and no worker idles long at the end (longest-processing-time-first scheduling).

    A chunk's cost is its kernel's block steps: its points' steps (the kernels' own count,
    window.total_steps, with the nominal transient) shared by the lanes, or its longest
    line, whichever is more (a line runs in one lane). With chunks of unequal cost (the
    contact cap makes the stiff points' steps shorter) the order alone took the default
    sweep on 2 workers from 1.70 × one worker to 1.98 × (README, Performance)."""
    from kernels import LANES, total_steps

    if len(todo) > MAX_ORDERED_CHUNKS or len(todo) < 3:
        return list(todo)
    nm = spec.numerics
    periods = nm["transient_periods"] + nm["record_periods"]
    lanes = max(LANES // (1 + nm["lyapunov_count"]), 1)
    cost = {}
    for i in todo:
        lo, hi = chunks.chunk_range(i)
        steps = total_steps(
            spec.points(lo, hi), nm["dt"], nm["samples_per_period"], nm["M"],
            nm["max_contact_resolution"], periods,
        )  # fmt: skip
        lines = spec.lines(lo, hi)
        longest = max(
            steps[lines.order[a:b]].sum()
            for a, b in zip(lines.first[:-1], lines.first[1:], strict=True)
        )
        cost[i] = max(steps.sum() / lanes, longest)
    return sorted(todo, key=lambda i: -cost[i])


def _compute(
    spec, chunks, todo, scheduler, timeout, state, bar, maps, failed, expected=None
) -> float:
    """Run the chunks ``todo`` on dask; persist and write each as it arrives. Returns the
    seconds it took (the kernels are warm already). ``expected(threads)``, once the
    cluster is up, says how long that should take.

    Tasks are submitted a few per worker thread at a time, so a grid of a million chunks
    costs the scheduler no more than one of a hundred. On any exit that is not the end
    (Ctrl-C, a write failure), the sweep's stop flag makes the kernels still running in this
    process return within a block of steps, and the outstanding tasks are cancelled.
    """
    from distributed import as_completed

    from sweep.compute import STOP_FLAGS

    spec_json = spec.to_json()
    token = uuid.uuid4().hex[:12]
    STOP_FLAGS[token] = stop = new_flag()
    futures: dict = {}
    start_time = time.perf_counter()  # the local cluster's start-up counts, as before
    try:
        with dask_client(scheduler, timeout) as client:
            queue = iter(todo)
            running = as_completed()

            def submit_next() -> None:
                i = next(queue, None)
                if i is not None:
                    lo, hi = chunks.chunk_range(i)
                    key = f"sweep-{spec.hash}-{token}-chunk-{i}"
                    fut = client.submit(
                        compute_chunk, spec_json, lo, hi, token, pure=False, key=key
                    )
                    futures[fut] = i
                    running.add(fut)

            threads = total_threads(client)
            if expected is not None:
                expected(threads)
            for _ in range(4 * threads + 4):
                submit_next()
            try:
                for fut in _completed(running, client, timeout, state):
                    i = futures.pop(fut)
                    lo, hi = chunks.chunk_range(i)
                    try:
                        result = fut.result()
                    except Exception as err:  # a failed task must not lose the others
                        failed[i] = f"{type(err).__name__}: {err}"
                        log.warning("chunk %d (points %d-%d) failed: %s", i, lo, hi - 1, failed[i])
                        result = failed_chunk(spec, lo, hi)
                    else:
                        _check_code(result.pop(CODE_KEY, None), client, fut, i, state)
                    # a Ctrl-C during the writes is held until they are done: landing inside
                    # netCDF4's C calls it was swallowed and the sweep ran on (issue 19)
                    with held_interrupts():
                        if i not in failed:
                            with _writing(chunks.chunk_path(i), state):
                                chunks.write_chunk(i, result)
                            state.kept += 1
                        with _writing(chunks.parts, state):
                            maps.add(lo, hi, result)
                    bar.update(hi - lo)
                    fut.release()
                    submit_next()
            except BaseException:
                stop[0] = 1
                client.cancel(list(futures))
                raise
            return time.perf_counter() - start_time
    finally:
        stop[0] = 1
        STOP_FLAGS.pop(token, None)


# how often the scheduler is asked whether it still has workers while no result comes
WORKERS_POLL = 1.0


def _completed(running, client, timeout: float, state: _KeptChunks):
    """The futures of ``running`` (an ``as_completed``) as they finish, like iterating it,
    but raising :class:`SweepError` once the scheduler has had no worker for ``timeout``
    seconds: dask keeps a task whose workers are all gone waiting for ever for one to join
    (every worker killed mid-sweep: no message and no progress, issue 19)."""
    gone_since = None
    asked = -math.inf
    while running.count():
        if running.has_ready():
            yield next(running)
            gone_since = None
            continue
        now = time.monotonic()
        if now - asked >= WORKERS_POLL:
            asked = now
            try:
                workers = len(client.nthreads())
            except Exception:  # noqa: BLE001 (a scheduler that does not answer has none)
                workers = 0
            if workers:
                gone_since = None
            elif gone_since is None:
                gone_since = now
            elif now - gone_since >= timeout:
                address = getattr(client.scheduler, "address", "the scheduler")
                raise SweepError(
                    f"the dask workers are gone: the scheduler at {address} has had none for "
                    f"{timeout:g} s (the scheduler timeout) with chunks still to compute. "
                    f"{state.kept_message()}; start workers (`dask worker {address}`) and "
                    "rerun the same command to resume, or pass a longer timeout (--timeout) "
                    "to wait for them"
                )
        # as_completed itself waits on this condition, 0.1 s at a time
        condition = getattr(running, "thread_condition", None)
        if condition is None:
            time.sleep(0.05)
        else:
            with condition:
                condition.wait(timeout=0.1)


def _check_code(identity, client, fut, i: int, state: _KeptChunks) -> None:
    """Refuse the result of a task whose worker runs other code (``sweep.code``): it is not
    written, and the sweep stops (with its chunks kept) rather than mixing two codes' numbers
    in one file. A result without an identity is from a version before tasks reported one."""
    theirs = identity.get("code_hash") if isinstance(identity, dict) else None
    if theirs == code_hash():
        return
    try:  # the worker that holds the result: the one that computed it
        worker = ", ".join(client.who_has([fut]).get(fut.key, ())) or "unknown"
    except Exception:  # noqa: BLE001 (only to name it)
        worker = "unknown"
    folder = identity.get("folder") if isinstance(identity, dict) else None
    where = f", its sweep package in {folder!r}" if folder else ""
    raise SweepError(
        f"the dask worker {worker} runs other code than this client (code "
        f"{theirs or 'unknown: a version before tasks reported it'}{where}; this client's "
        f"code {code_hash()}, from {str(FOLDER)!r}): its result for chunk {i} is not written, "
        f"so that no file mixes two codes' numbers. {state.kept_message()}; install the same "
        "version of the package (and of NumPy, SciPy, Numba) on every worker, then rerun the "
        "same sweep to resume"
    )


def run(
    grid: dict,
    fixed: dict | None = None,
    numerics: dict | None = None,
    store: str | Path = "maps.nc",
    chunk_size: int = 64,
    scheduler=None,
    progress: bool | None = None,
    overwrite: bool = False,
    argv: list[str] | None = None,
    limits: dict | None = None,
    timeout: float = 10.0,
    continuation: dict | None = None,
) -> xr.Dataset:
    """Run a sweep over a grid of any model parameters and return its maps (also written to
    ``store``).

    ``grid`` maps parameter names (``sweep.params.MODEL_NAMES``: omega, m, kappa, d, E, g1,
    g2, x0, xdot0, a2, u0, v0) to lists, scalars or ``{"start", "stop", "num", "log"}``;
    ω, m, κ, d are dims of the file whatever is given (one value from ``fixed`` or the
    defaults if not in ``grid``), the other axes follow in the order given. ``fixed`` sets
    the parameters that are not axes; ``numerics`` the time step, windows, steady-state
    test and reductions (``sweep.grid.SWEEP_NUMERICS_DEFAULTS``). ``continuation``
    (``{"axis": name, "direction": "up" | "down" | "both"}``) runs each line along that axis
    in order, each point from the final state of the one before it (numerics §10); the file
    gains a ``direction`` dim, and a task is ``ceil(chunk_size / line length)`` whole lines.
    Before any work the sweep's size, memory, file and steps are estimated and refused
    beyond ``limits`` (``sweep.limits.LIMITS_DEFAULTS``; raise one explicitly to go on).
    Chunks of ``chunk_size`` points run as dask tasks on ``scheduler`` (None: local, all
    cores; or a dask.distributed address or Client, which must answer and have a worker
    within ``timeout`` seconds). Finished chunks are persisted as they arrive, checksummed
    (``sweep.parts``): rerunning the same call after an interruption resumes. A chunk whose
    task raises is marked ``status = task_failed`` (attribute ``failed_chunks``) and the
    sweep goes on; rerunning retries it. A finished store of the same spec is returned as it
    is; one of another spec is only replaced with ``overwrite=True``. Two sweeps cannot
    write one store at once. Raises ValueError for bad input or a store that would mix
    results, ``sweep.SweepError`` when the store cannot be written, the scheduler does not
    answer or has had no worker for ``timeout`` seconds mid-sweep (all gone), or a worker
    or the store's unfinished chunks run other code (``sweep.code``),
    and KeyboardInterrupt (within a second or two) on Ctrl-C; the finished chunks are kept
    in every case.
    """
    bounds = check_limits(limits)
    spec = make_spec(grid, fixed, numerics, bounds, continuation)
    asked_chunk_size = chunk_size = _check_run_arguments(chunk_size, timeout, scheduler)
    if spec.continuation:  # whole lines: a line's points run one after the other
        chunk_size = -(-chunk_size // spec.line_length) * spec.line_length
    store = check_writable(store, "store", STORE_BESIDE, inside=".parts")
    check_store_path(store)
    _check_chunk_memory(spec, chunk_size, scheduler, bounds)
    if isinstance(scheduler, str):
        identify(scheduler, timeout)  # before the store is touched: an address that does not
        # answer leaves nothing behind
    if progress is None:
        progress = sys.stderr.isatty()
    log.info("sweep %s: %s", spec.hash, spec.estimate.describe())
    _warn_if_disk_short(store, spec.estimate.file_bytes)

    with store_lock(store):
        with _writing(parts_of(store)):
            if _finished(store, spec, overwrite):
                return xr.open_dataset(store)
            api = call_text(
                "sweep.run",
                {
                    "grid": grid, "fixed": fixed, "numerics": numerics, "store": store,
                    # the call as it was made (history said chunk_size=29 where 1 was
                    # passed and rounded up to whole lines: issue 20)
                    "chunk_size": asked_chunk_size, "continuation": continuation,
                    "limits": limits,
                },
            )  # fmt: skip
            history = history_line(argv, api)
            chunks = ChunkStore.open(store, spec, chunk_size, history, overwrite)
        state = _KeptChunks(chunks)
        state.kept = chunks.recorded_count()  # until they are verified, what a rerun may reuse
        failed: dict[int, str] = {}
        try:
            # the file being filled lives in the parts folder: a killed sweep leaves nothing
            # beside the store
            with _writing(store, state), atomic_path(store, chunks.parts) as tmp:
                with MapsWriter(tmp, spec) as maps:
                    done = set()
                    for i, result in chunks.verified():
                        maps.add(*chunks.chunk_range(i), result)
                        done.add(i)
                    state.kept = len(done)
                    todo = [i for i in range(chunks.n_chunks) if i not in done]
                    new_points = sum(np.subtract(*chunks.chunk_range(i)[::-1]) for i in todo)
                    if done:
                        log.info(
                            "resuming %s: %d of %d chunks already done",
                            store,
                            len(done),
                            chunks.n_chunks,
                        )
                    if todo:
                        rate = _warm_kernels(spec)
                        initial = spec.n_points - int(new_points)
                        todo = longest_first(spec, chunks, todo)
                        with _progress_bar(spec.n_points, initial, progress) as bar:
                            expected = partial(_log_expected, spec, int(new_points), rate)
                            elapsed = _compute(
                                spec, chunks, todo, scheduler, timeout, state, bar, maps, failed,
                                expected,
                            )  # fmt: skip
                        rate = new_points / max(elapsed, 1e-9)
                        log.info("%d points in %.1f s (%.1f points/s)", new_points, elapsed, rate)
                    attrs = _file_attributes(spec, chunks.history)
                    omega = spec.axes["omega"]
                    # peaks on one branch each (period, regime; up and down along ω)
                    branches = {n: maps.variables[n][:] for n in ("period", "regime")}
                    along = spec.continuation and spec.continuation["axis"] == "omega"
                    branches["paired_directions"] = bool(along) and len(spec.directions) == 2
                    resonances = resonance_maps(maps.amplitude, omega, maps.n_peaks, **branches)
                    maps.finish({**attrs, "failed_chunks": len(failed)}, resonances)
                    write_basins(tmp)  # when the grid has initial-state axes (sweep.basins)
                    _warn_if_unsettled(spec, maps.unsettled)
        except BaseException as err:
            if not chunks.remove_if_empty() and isinstance(err, KeyboardInterrupt):
                log.warning("interrupted. %s; rerun the same sweep to resume", state.kept_message())
            raise
        if failed:
            first = failed[min(failed)]
            message = (
                f"{len(failed)} of {chunks.n_chunks} chunk(s) failed (first: {first}); their "
                f"points have status task_failed in {str(store)!r} and their parts are kept: "
                "rerun the same sweep to retry them"
            )
            log.warning("%s", message)
            warnings.warn(message, RuntimeWarning, stacklevel=2)
        else:
            chunks.remove()
    ds = xr.open_dataset(store)
    _warn_if_not_ok(ds)
    return ds


def _warn_if_not_ok(ds: xr.Dataset) -> None:
    """Say how many points of the file are not ok, by status and with each status's advice:
    a sweep whose every point had its squares out of float64's range exited 0 and its log
    never said so (issue 19); the file flags them, the log now does too."""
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


def _check_run_arguments(chunk_size, timeout, scheduler) -> int:
    """Refuse a bad chunk size, timeout or scheduler; returns the chunk size as an int."""
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, Integral) or chunk_size < 1:
        raise ValueError(f"chunk_size must be an integer >= 1, got {chunk_size!r}")
    if isinstance(timeout, bool) or not isinstance(timeout, Real) or not 0 < timeout < math.inf:
        raise ValueError(f"timeout must be a number of seconds > 0, got {timeout!r}")
    if scheduler is not None and not isinstance(scheduler, str):
        from distributed import Client

        if not isinstance(scheduler, Client):
            raise ValueError(
                f"scheduler must be None, a dask.distributed address or Client, got {scheduler!r}"
            )
    return int(chunk_size)


def _check_chunk_memory(spec: SweepSpec, chunk_size: int, scheduler, bounds: dict) -> None:
    """Refuse chunks whose kernels and results, with the maps, exceed max_memory here."""
    threads = (os.cpu_count() or 1) if scheduler is None else 1  # local tasks run here
    points = min(chunk_size, spec.n_points)
    in_flight = limits_mod.chunk_bytes(spec.numerics, points) * 2 * threads
    total = spec.estimate.maps_bytes + in_flight
    if total > bounds["max_memory"]:
        limits_mod.refuse(
            f"this sweep's chunks of {chunk_size} points ({threads} at a time, "
            f"{limits_mod.format_bytes(in_flight)} in flight)",
            [("max_memory", total, bounds["max_memory"])],
            bounds,
        )


def _other_sweeps_parts(parts: Path, spec: SweepSpec) -> str:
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


def _finished(store: Path, spec: SweepSpec, overwrite: bool) -> bool:
    """True if ``store`` already holds this sweep complete (leftover parts are removed);
    refuse a store of anything else unless ``overwrite``."""
    if not store.exists():
        return False
    previous, previous_failed = finished_store(store)
    theirs = _file_code_hash(store) if previous == spec.hash else None
    stale = theirs is not None and theirs != code_hash()
    if stale and not overwrite:
        # the same sweep by other code: its numbers are that code's (issue 19's rule, never
        # mixed, for a finished file too: a rerun after an upgrade must not keep the old
        # spectra or peaks in silence); with overwrite it is recomputed
        raise SweepError(
            f"store {str(store)!r} holds this sweep computed by other code (code {theirs}; "
            f"this code is {code_hash()}, from {str(FOLDER)!r}); rerun with --overwrite "
            "(overwrite=True) to recompute it with this code, or choose another store"
        )
    if previous == spec.hash and previous_failed == 0 and not stale:
        parts = parts_of(store)
        other = _other_sweeps_parts(parts, spec)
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


def _file_attributes(spec: SweepSpec, history: str) -> dict:
    attrs = {
        **provenance(),
        "title": f"beam with a slider: ({', '.join(spec.axes)}) sweep "
        "(Dumont, Kuttler, Shillor 2003)",
        "history": history,
        "spec": spec.to_json(),
        "spec_hash": spec.hash,
        "code_hash": code_hash(),  # the code every chunk was computed by (sweep.code)
        "grid_axes": " ".join(spec.dims),
    }
    if spec.continuation:
        attrs["continuation_axis"] = spec.continuation["axis"]
        attrs["continuation_direction"] = spec.continuation["direction"]
    # netCDF has no boolean attributes: true/false as 1/0
    numerics = {
        k: int(v) if isinstance(v, bool) else v for k, v in spec.numerics.items() if v is not None
    }
    return {**attrs, **spec.fixed, **numerics}


def _warn_if_unsettled(spec: SweepSpec, unsettled: int) -> None:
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
        nm["max_transient_periods"],
    )


def _warn_if_disk_short(store: Path, file_bytes: float) -> None:
    """The parts and the file each take up to the estimate: say so if the disk has less."""
    try:
        free = shutil.disk_usage(store.parent if str(store.parent) else ".").free
    except OSError:
        return
    if 2 * file_bytes > free:
        log.warning(
            "%s may not fit: the sweep's parts and file take up to %s (uncompressed), the disk "
            "has %s free; a full disk stops the sweep with its finished chunks kept",
            store,
            limits_mod.format_bytes(2 * file_bytes),
            limits_mod.format_bytes(free),
        )
