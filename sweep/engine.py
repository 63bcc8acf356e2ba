"""``sweep.run``: map the chunk kernel over a grid on dask, persist, consolidate."""

from __future__ import annotations

import logging
import os
import sys
import time
from contextlib import contextmanager
from numbers import Integral
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr
from scipy.signal import find_peaks

from sweep.compute import compute_chunk
from sweep.grid import AXES, SweepSpec, make_spec
from sweep.io import atomic_path, check_writable, history_line
from sweep.store import ChunkStore, MapsWriter, failed_chunk, resonance_peak_count

log = logging.getLogger("sweep")


def resonance_maps(spec: SweepSpec, amplitude: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each (m, κ, d): the ω of the interior peaks of tip_amplitude(ω), strongest first.

    A peak must stand out of its surroundings by 10 % of the curve's range (scipy's
    prominence), so a flat or monotone curve, or one that only jitters, has none. Unused
    slots are NaN.
    """
    n_peaks = resonance_peak_count(spec)
    n_o, n_m, n_k, n_d = spec.shape
    res_omega = np.full((n_m, n_k, n_d, n_peaks), np.nan)
    res_amp = np.full((n_m, n_k, n_d, n_peaks), np.nan)
    omega = spec.axes["omega"]
    for i_m in range(n_m):
        for i_k in range(n_k):
            for i_d in range(n_d):
                curve = amplitude[:, i_m, i_k, i_d]
                finite = np.isfinite(curve)
                if finite.sum() < 3:
                    continue
                filled = np.where(finite, curve, np.nanmin(curve))
                spread = float(np.nanmax(curve) - np.nanmin(curve))
                peaks, _ = find_peaks(filled, prominence=max(0.1 * spread, 1e-300))
                peaks = peaks[np.argsort(-filled[peaks], kind="stable")][:n_peaks]
                res_omega[i_m, i_k, i_d, : peaks.size] = omega[peaks]
                res_amp[i_m, i_k, i_d, : peaks.size] = filled[peaks]
    return res_omega, res_amp


def _spec_hash_of(path: Path) -> str | None:
    try:
        with netCDF4.Dataset(path) as nc:
            return getattr(nc, "spec_hash", None)
    except OSError:
        return None


# The in-process cluster has no dashboard; its worker's statistical profiler (a stack sample
# every 10 ms) and its monitors only cost CPU that the kernels would use: on 2 cores they
# took 5 % of one, and a 2-worker sweep shares that with its kernels.
LOCAL_CLUSTER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.system-monitor.interval": "10s",
    "distributed.worker.memory.monitor-interval": "1s",
}


@contextmanager
def local_client(threads: int | None = None):
    """A Client of an in-process cluster: one worker with ``threads`` threads (default: one
    per core; the kernels release the GIL), so it needs no setup and compiles once."""
    import dask
    from distributed import Client, LocalCluster

    with dask.config.set(LOCAL_CLUSTER_CONFIG):
        cluster = LocalCluster(
            n_workers=1,
            threads_per_worker=threads or os.cpu_count() or 1,
            processes=False,
            dashboard_address=None,
        )
        with cluster, Client(cluster) as client:
            yield client


@contextmanager
def dask_client(scheduler):
    """A dask.distributed Client: the one given, one at an address, or :func:`local_client`."""
    from distributed import Client

    if scheduler is None:
        with local_client() as client:
            yield client
    elif isinstance(scheduler, Client):
        yield scheduler
    elif isinstance(scheduler, str):
        with Client(scheduler) as client:
            yield client
    else:
        raise ValueError(
            f"scheduler must be None, a dask.distributed address or Client, got {scheduler!r}"
        )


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


def _compute(spec, chunks, todo, scheduler, done_points, progress, maps, failed) -> float:
    """Run the chunks ``todo`` on dask; persist and write each as it arrives. Returns the
    seconds it took, from when the kernels were warm."""
    from distributed import as_completed

    from sweep.compute import warm_kernels

    seconds, cached = warm_kernels()
    log.info(
        "kernels %s in %.1f s",
        "loaded from Numba's on-disk cache"
        if cached
        else "compiled (cached on disk for the next run)",
        seconds,
    )
    start_time = time.perf_counter()
    spec_json = spec.to_json()
    with (
        dask_client(scheduler) as client,
        _progress_bar(spec.n_points, int(done_points), progress) as bar,
    ):
        futures = {}
        for i in todo:
            lo, hi = chunks.chunk_range(i)
            fut = client.submit(
                compute_chunk, spec_json, lo, hi, pure=False, key=f"sweep-{spec.hash}-chunk-{i}"
            )
            futures[fut] = i
        for fut in as_completed(futures):
            i = futures[fut]
            lo, hi = chunks.chunk_range(i)
            try:
                result = fut.result()
            except Exception as err:  # a failed task must not lose the others
                failed[i] = f"{type(err).__name__}: {err}"
                log.warning("chunk %d (points %d-%d) failed: %s", i, lo, hi - 1, failed[i])
                result = failed_chunk(spec, lo, hi)
            else:
                chunks.write_chunk(i, result)
            maps.add(lo, hi, result)
            bar.update(hi - lo)
            fut.release()
    return time.perf_counter() - start_time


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
) -> xr.Dataset:
    """Run a sweep over an (ω, m, κ, d) grid and return its maps (also written to ``store``).

    ``grid`` maps axis names (omega, m, kappa, d) to lists, scalars or
    ``{"start", "stop", "num", "log"}``; an axis not given is one value from ``fixed`` or
    the defaults. ``fixed`` sets the other model parameters (E, g1, g2, x0, xdot0, a2);
    ``numerics`` the time step, windows and reductions (``sweep.grid.NUMERICS_DEFAULTS``).
    Chunks of ``chunk_size`` points run as dask tasks on ``scheduler`` (None: local, all
    cores; or a dask.distributed address or Client). Finished chunks are persisted as they
    arrive: rerunning the same call after an interruption resumes. A chunk whose task
    raises is marked ``status = task_failed`` and the sweep goes on. A finished store of
    the same spec is returned as it is; one of another spec is only replaced with
    ``overwrite=True``.
    """
    spec = make_spec(grid, fixed, numerics)
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, Integral) or chunk_size < 1:
        raise ValueError(f"chunk_size must be an integer >= 1, got {chunk_size!r}")
    store = check_writable(store, "store")
    if scheduler is not None and not isinstance(scheduler, str):
        from distributed import Client

        if not isinstance(scheduler, Client):
            raise ValueError(
                f"scheduler must be None, a dask.distributed address or Client, got {scheduler!r}"
            )
    if progress is None:
        progress = sys.stderr.isatty()
    parts = store.with_name(store.name + ".parts")
    if store.exists() and not parts.exists():
        previous = _spec_hash_of(store)
        if previous == spec.hash:
            log.info("%s already holds this sweep (spec %s): nothing to compute", store, spec.hash)
            return xr.open_dataset(store)
        if not overwrite:
            raise ValueError(
                f"store {str(store)!r} exists and holds "
                + (f"another sweep (spec {previous})" if previous else "something else")
                + "; choose another store or pass overwrite=True (--overwrite)"
            )

    chunks = ChunkStore.open(store, spec, int(chunk_size), history_line(argv))
    done = chunks.done()
    todo = [i for i in range(chunks.n_chunks) if i not in done]
    done_points = sum(np.subtract(*chunks.chunk_range(i)[::-1]) for i in done)
    if done:
        log.info("resuming %s: %d of %d chunks already done", store, len(done), chunks.n_chunks)
    failed: dict[int, str] = {}
    from sweep.simulate import provenance

    attrs = {
        **provenance(),
        "title": "beam with a slider: (omega, m, kappa, d) sweep (Dumont, Kuttler, Shillor 2003)",
        "history": chunks.history,
        "spec": spec.to_json(),
        "spec_hash": spec.hash,
        "grid_axes": " ".join(AXES),
    }
    for name, value in {**spec.fixed, **spec.numerics}.items():
        attrs[name] = value
    # the file being filled lives in the parts folder: a killed sweep leaves nothing beside it
    with atomic_path(store, chunks.parts) as tmp, MapsWriter(tmp, spec) as maps:
        for i in sorted(done):
            maps.add(*chunks.chunk_range(i), chunks.read_chunk(i))
        if todo:
            elapsed = _compute(spec, chunks, todo, scheduler, done_points, progress, maps, failed)
        maps.finish({**attrs, "failed_chunks": len(failed)}, lambda a: resonance_maps(spec, a))
    if failed:
        log.warning("%d chunk(s) failed; rerun the same sweep to retry them", len(failed))
    else:
        chunks.remove()
    if todo:
        rate = (spec.n_points - done_points) / max(elapsed, 1e-9)
        log.info("%d points in %.1f s (%.1f points/s)", spec.n_points - done_points, elapsed, rate)
    return xr.open_dataset(store)
