"""``sweep.run``: map the chunk kernel over a grid on dask, persist, consolidate."""

from __future__ import annotations

import logging
import math
import os
import sys
import warnings
from functools import partial
from numbers import Integral, Real
from pathlib import Path

import numpy as np
import xarray as xr

from sweep.analysis import resonance_maps, write_basins
from sweep.engine.dispatch import compute_chunks, longest_first, progress_bar
from sweep.engine.scheduler import identify
from sweep.spec import SweepSpec, check_limits, make_spec
from sweep.spec import limits as limits_mod
from sweep.store import (
    STORE_BESIDE,
    ChunkStore,
    KeptChunks,
    MapsWriter,
    atomic_path,
    call_text,
    check_store_path,
    check_writable,
    file_attributes,
    finished_here,
    history_line,
    parts_of,
    store_lock,
    warn_if_disk_short,
    warn_if_not_ok,
    warn_if_unsettled,
    writing_store,
)

log = logging.getLogger("sweep")


# the cold compile of the default sweep's kernels on a 2-core machine (docs/performance.md)
FIRST_COMPILE = "one to two minutes"


def _warm_kernels(spec: SweepSpec) -> float:
    """:func:`warm_sweep_kernels` for the sweep's version; then measure this machine's speed
    for its numerics (``compute.measure_rate``). Returns the point-steps per second of one
    core."""
    from sweep.engine.compute import measure_rate

    warm_sweep_kernels(spec.numerics.lyapunov_count > 0, spec.rail)
    return measure_rate(spec)


def warm_sweep_kernels(tangents: bool, rail: bool, level: int = logging.INFO) -> None:
    """Compile the batched kernel's version (with tangent lanes or not, with the rail's
    terms or not) once, or load it from Numba's cache, and say which; a cold compile is
    announced before it starts, at ``level``."""
    from sweep.engine.compute import warm_kernels
    from sweep.engine.warmup import on_disk

    if not on_disk(tangents, rail):
        log.log(
            level,
            "compiling the Numba kernels for this machine: once, about %s on a 2-core machine; "
            "later runs load them from the disk cache",
            FIRST_COMPILE,
        )
    seconds, cached = warm_kernels(int(tangents), rail)
    log.info(
        "kernels %s in %.1f s",
        "loaded from Numba's on-disk cache"
        if cached
        else "compiled (cached on disk for the next run)",
        seconds,
    )


def _log_expected(spec: SweepSpec, new_points: int, rate: float, threads: int) -> None:
    """The sweep's expected time at this machine's measured ``rate`` on ``threads`` cores:
    the estimate's point-steps over the rate a sample of the grid's own points took for
    theirs (``compute.measure_rate``; its accuracy: docs/store.md, Limits)."""
    steps = spec.estimate.point_steps * new_points / spec.n_points
    seconds = steps / rate / max(1, min(threads, new_points))
    log.info(
        "expected ≈ %s on %d core%s at this machine's %s point-steps/s a core (measured just now)",
        limits_mod.format_seconds(seconds),
        threads,
        "" if threads == 1 else "s",
        limits_mod.format_number(rate),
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
    test and reductions (``sweep.spec.numerics.SWEEP_NUMERICS_DEFAULTS``). ``continuation``
    (``{"axis": name, "direction": "up" | "down" | "both"}``) runs each line along that axis
    in order, each point from the final state of the one before it (numerics §10); the file
    gains a ``direction`` dim, and a task is ``ceil(chunk_size / line length)`` whole lines.
    Before any work the sweep's size, memory, file and steps are estimated and refused
    beyond ``limits`` (``sweep.spec.limits.LIMITS_DEFAULTS``; raise one explicitly to go on).
    Chunks of ``chunk_size`` points run as dask tasks on ``scheduler`` (None: local, all
    cores; or a dask.distributed address or Client, which must answer and have a worker
    within ``timeout`` seconds). Finished chunks are persisted as they arrive, checksummed
    (``sweep.store.parts``): rerunning the same call after an interruption resumes. A chunk whose
    task raises is marked ``status = task_failed`` (attribute ``failed_chunks``) and the
    sweep goes on; rerunning retries it. A finished store of the same spec is returned as it
    is; one of another spec is only replaced with ``overwrite=True``. Two sweeps cannot
    write one store at once. Raises ValueError for bad input or a store that would mix
    results, ``sweep.SweepError`` when the store cannot be written, the scheduler does not
    answer or has had no worker for ``timeout`` seconds mid-sweep (all gone), or a worker
    or the store's unfinished chunks run other code (``sweep.store.code``),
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
    if isinstance(scheduler, str):  # before the store is touched: nothing is left behind
        identify(scheduler, timeout)
    if progress is None:
        progress = sys.stderr.isatty()
    log.info("sweep %s: %s", spec.hash, spec.estimate.describe())
    warn_if_disk_short(store, spec.estimate.file_bytes)

    with store_lock(store):
        with writing_store(parts_of(store)):
            if finished_here(store, spec, overwrite):
                return xr.open_dataset(store)
            # the call as it was made (history said chunk_size=29 where 1 was passed and
            # rounded up to whole lines)
            called = {"grid": grid, "fixed": fixed, "numerics": numerics, "store": store}
            called.update(chunk_size=asked_chunk_size, continuation=continuation, limits=limits)
            history = history_line(argv, call_text("sweep.run", called))
            chunks = ChunkStore.open(store, spec, chunk_size, history, overwrite)
        state = KeptChunks(chunks)
        state.kept = chunks.recorded_count()  # until they are verified, what a rerun may reuse
        failed: dict[int, str] = {}
        try:
            _fill(spec, chunks, store, state, scheduler, timeout, progress, failed)
        except BaseException as err:
            if not chunks.remove_if_empty() and isinstance(err, KeyboardInterrupt):
                log.warning("interrupted. %s; rerun the same sweep to resume", state.kept_message())
            raise
        _keep_if_failed(chunks, store, failed)
    ds = xr.open_dataset(store)
    warn_if_not_ok(ds)
    return ds


def _keep_if_failed(chunks: ChunkStore, store: Path, failed: dict[int, str]) -> None:
    """Remove the parts folder of a whole sweep; keep it where chunks failed, and say so."""
    if not failed:
        chunks.remove()
        return
    first = failed[min(failed)]
    message = (
        f"{len(failed)} of {chunks.n_chunks} chunk(s) failed (first: {first}); their "
        f"points have status task_failed in {str(store)!r} and their parts are kept: "
        "rerun the same sweep to retry them"
    )
    log.warning("%s", message)
    warnings.warn(message, RuntimeWarning, stacklevel=3)  # sweep.run's caller


def _fill(spec, chunks, store, state, scheduler, timeout, progress, failed) -> None:
    """Fill the maps file: the verified chunks of an earlier run first, then the rest computed
    on dask (``dispatch``), then the resonance peaks and the file's attributes; the file is
    renamed onto ``store`` only once whole."""
    # the file being filled lives in the parts folder: a killed sweep leaves nothing
    # beside the store
    with writing_store(store, state), atomic_path(store, chunks.parts) as tmp:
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
                with progress_bar(spec.n_points, initial, progress) as bar:
                    expected = partial(_log_expected, spec, int(new_points), rate)
                    elapsed = compute_chunks(
                        spec, chunks, todo, scheduler, timeout, state, bar, maps, failed,
                        expected,
                    )  # fmt: skip
                rate = new_points / max(elapsed, 1e-9)
                log.info("%d points in %.1f s (%.1f points/s)", new_points, elapsed, rate)
            _finish_maps(spec, chunks.history, maps, len(failed))
            write_basins(tmp)  # when the grid has initial-state axes (sweep.analysis.basins)
            warn_if_unsettled(spec, maps.unsettled)


def _finish_maps(spec: SweepSpec, history: str, maps: MapsWriter, failed: int) -> None:
    """The file's attributes and the resonance peaks, once every chunk is in."""
    attrs = file_attributes(spec, history)
    # peaks on one branch each (period, regime; up and down along ω)
    branches = {n: maps.variables[n][:] for n in ("period", "regime")}
    along = spec.continuation and spec.continuation["axis"] == "omega"
    branches["paired_directions"] = bool(along) and len(spec.directions) == 2
    resonances = resonance_maps(maps.amplitude, spec.axes["omega"], maps.n_peaks, **branches)
    maps.finish({**attrs, "failed_chunks": failed}, resonances)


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
