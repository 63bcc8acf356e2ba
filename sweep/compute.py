"""One chunk of grid points: the Numba kernel, then the spectral reductions right after it.

This is the function a dask task runs; it takes the spec's JSON (small, picklable) and a
range of flat point numbers, and returns only per-point summaries.
"""

from __future__ import annotations

import numpy as np

from kernels import cancel, window
from kernels.batch import run_chunk_batched
from kernels.containers import PARAM, ChunkConfig, ChunkOutputs, Lines, Starts
from kernels.layout import LANES
from kernels.reduce import run_chunk
from sweep import params
from sweep.grid import SweepSpec, make_spec, spec_from_json
from sweep.reductions import spectral_reductions
from sweep.variables import extra_size


class Cancelled(Exception):
    """A chunk stopped part-way because its sweep was interrupted; nothing of it is kept."""


# Stop flags of the sweeps running in this process, by run token (``engine.run`` makes one
# per sweep). A task in a thread of the in-process cluster finds its sweep's flag here and
# its kernel returns within a block of steps of Ctrl-C; a task in another process finds
# none and runs to the end (its client no longer waits for it).
STOP_FLAGS: dict[str, np.ndarray] = {}


def chunk_config(spec: SweepSpec) -> ChunkConfig:
    """What every point of a chunk of this sweep shares (``kernels.containers``)."""
    nm = spec.numerics
    return ChunkConfig(
        M=nm["M"],
        scheme=params.SCHEMES[nm["scheme"]],
        forcing=params.FORCINGS[nm["forcing"]],
        alpha=nm["alpha"],
        dt=nm["dt"],
        transient_periods=nm["transient_periods"],
        record_periods=nm["record_periods"],
        samples_per_period=nm["samples_per_period"],
        period_max=nm["period_max"],
        period_tol=nm["period_tol"],
        max_resolution=nm["max_contact_resolution"],
        steady_tol=nm["steady_tol"],
        max_transient_periods=nm["max_transient_periods"],
        lyapunov_count=nm["lyapunov_count"],
    )


# the kernel's per-point outputs that are map variables under the same names
PER_POINT = ChunkOutputs._fields[: ChunkOutputs._fields.index("tips")]


def no_starts(n: int, M: int) -> Starts:
    """``Starts`` for n points that all start from their own initial state."""
    return Starts(np.full(n, -1, dtype=np.int64), np.empty((0, 3, M)), np.empty((0, 4)))


def compute_points(
    spec: SweepSpec,
    points: np.ndarray,
    lines: Lines | None = None,
    starts: Starts | None = None,
    stop: np.ndarray | None = None,
) -> dict:
    """Every map variable for the given parameter rows (``kernels.containers.PARAM``).

    ``lines`` (default: every point alone) is the order they run in and what each carries
    over (``SweepSpec.lines``); ``starts`` gives initial states (default: none). ``stop`` (a
    ``kernels.cancel`` flag) raised while the kernel runs makes it return early and this
    raise :class:`Cancelled`.
    """
    nm = spec.numerics
    R, S, M = nm["record_periods"], nm["samples_per_period"], nm["M"]
    n = points.shape[0]
    out = window.chunk_outputs(n, R, S, M, nm["lyapunov_count"])
    flag = cancel.new_flag() if stop is None else stop
    if lines is None:
        lines = Lines(np.arange(n + 1, dtype=np.int64), np.arange(n, dtype=np.int64))
    starts = no_starts(n, M) if starts is None else starts
    rows = np.ascontiguousarray(points, dtype=float)
    # a point with k tangent vectors takes 1 + k lanes; beyond a block, the reference kernel
    kernel = run_chunk_batched if 1 + nm["lyapunov_count"] <= LANES else run_chunk
    if kernel(rows, chunk_config(spec), lines, starts, out, flag):
        raise Cancelled("the chunk was stopped part-way (the sweep was interrupted)")
    result = {name: getattr(out, name) for name in PER_POINT}
    spectral = spectral_reductions(out.tips, nm, out.periods)
    result["spectrum"] = spectral["spectrum"]
    result["noise_fraction"] = spectral["noise_fraction"]
    result["dominant_frequency"] = spectral["dominant_order"] * rows[:, PARAM.omega]
    result["period"] = out.periods
    kept = slice(R + 1 - extra_size(nm, "strobe"), None)
    for name, component in (("strobe_tip", 0), ("strobe_tip_velocity", 1), ("strobe_slider", 3)):
        result[name] = out.strobe[:, kept, component].copy()
    result["status"] = out.codes
    result["transient_periods_used"] = out.transient_used
    result["steady"] = out.steady
    for name, j in (("final_u", 0), ("final_v", 1), ("final_a", 2)):
        result[name] = out.final_beam[:, j, :].copy()
    for name, j in (("final_x", 0), ("final_xdot", 1), ("final_xddot", 2)):
        result[name] = out.final_slider[:, j].copy()
    result["final_contact_force"] = out.final_slider[:, 3].copy()
    if nm["lyapunov_count"]:
        result["lyapunov"] = out.lyapunov
    return result


def warm_kernels() -> tuple[float, bool]:
    """Compile the sweep's kernels, or load them from Numba's on-disk cache, once.

    Returns (seconds, loaded_from_cache). A tiny chunk exercises every kernel a sweep
    calls, so no task pays for compilation afterwards.
    """
    import time

    start = time.perf_counter()
    spec = make_spec(
        {"omega": [100.0]},
        {},
        {"transient_periods": 0, "record_periods": 2, "samples_per_period": 8, "max_order": 2},
    )
    compute_points(spec, spec.points(0, 1), spec.lines(0, 1))
    hits = sum(run_chunk_batched.stats.cache_hits.values())
    return time.perf_counter() - start, hits > 0


def compute_chunk(spec_json: str, start: int, stop: int, run_token: str = "") -> dict:
    """Task body: rebuild the spec from its JSON, compute points start … stop−1.

    ``run_token`` names the sweep's stop flag in :data:`STOP_FLAGS` (if this task runs in
    the sweep's own process).
    """
    import numba

    numba.set_num_threads(1)  # one core per task: dask already runs tasks in parallel
    spec = spec_from_json(spec_json)
    return compute_points(
        spec, spec.points(start, stop), spec.lines(start, stop), None, STOP_FLAGS.get(run_token)
    )
