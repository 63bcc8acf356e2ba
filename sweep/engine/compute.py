"""One chunk of grid points: the Numba kernel, then the spectral reductions right after it.

This is the function a dask task runs; it takes the spec's JSON (small, picklable) and a
range of flat point numbers, and returns only per-point summaries.
"""

from __future__ import annotations

import contextlib

import numpy as np

from kernels import (
    LANES,
    PARAM,
    ChunkConfig,
    ChunkOutputs,
    Lines,
    Numerics,
    Starts,
    chunk_outputs,
    new_flag,
    run_chunk,
    run_chunk_batched,
    run_pool,
    status,
    total_steps,
)
from sweep import params
from sweep.analysis import spectral_reductions, verdict
from sweep.periodic import stiff_steps, true_period_orbit
from sweep.spec import SweepSpec, make_spec, spec_from_json, squares_out_of_range
from sweep.store import code
from sweep.variables import KERNEL_SOURCES, extra_size


class Cancelled(Exception):
    """A chunk stopped part-way because its sweep was interrupted; nothing of it is kept."""


# Stop flags of the sweeps running in this process, by run token (``runner.run`` makes one
# per sweep). A task in a thread of the in-process cluster finds its sweep's flag here and
# its kernel returns within a block of steps of Ctrl-C; a task in another process finds
# none and runs to the end (its client no longer waits for it).
STOP_FLAGS: dict[str, np.ndarray] = {}


def chunk_config(spec: SweepSpec) -> ChunkConfig:
    """What every point of a chunk of this sweep shares (``kernels.containers``)."""
    nm = spec.numerics
    return ChunkConfig(
        M=nm.M,
        scheme=params.SCHEMES[nm.scheme],
        forcing=params.FORCINGS[nm.forcing],
        alpha=nm.alpha,
        dt=nm.dt,
        transient_periods=nm.transient_periods,
        record_periods=nm.record_periods,
        samples_per_period=nm.samples_per_period,
        period_max=nm.period_max,
        period_tol=nm.period_tol,
        max_resolution=nm.max_contact_resolution,
        steady_tol=nm.steady_tol,
        max_transient_periods=nm.max_transient_periods,
        lyapunov_count=nm.lyapunov_count,
        step_divisor=1,
    )


def from_kernel(out: ChunkOutputs, first_strobe: int) -> dict:
    """The map variables the kernel fills, from the ChunkOutputs field and component each
    names (``maps.MapVariable.kernel``); of the strobe rows, those from ``first_strobe``
    on."""
    result = {}
    for name, (field, component) in KERNEL_SOURCES.items():
        values = getattr(out, field)
        if field == "strobe":
            values = values[:, first_strobe:, component]
        elif component is not None:
            # the beam's (n, 3, M) has the component before the nodes; the slider's last
            values = values[:, component, :] if values.ndim == 3 else values[:, component]
        result[name] = values.copy() if component is not None else values
    return result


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
    R, S, M = nm.record_periods, nm.samples_per_period, nm.M
    n = points.shape[0]
    out = chunk_outputs(n, R, S, M, nm.lyapunov_count)
    flag = new_flag() if stop is None else stop
    if lines is None:
        lines = Lines(np.arange(n + 1, dtype=np.int64), np.arange(n, dtype=np.int64))
    starts = no_starts(n, M) if starts is None else starts
    rows = np.ascontiguousarray(points, dtype=float)
    # a point with k tangent vectors takes 1 + k lanes; beyond a block, the reference kernel
    kernel = run_chunk_batched if 1 + nm.lyapunov_count <= LANES else run_chunk
    config = chunk_config(spec)
    if kernel(rows, config, lines, starts, out, flag):
        raise Cancelled("the chunk was stopped part-way (the sweep was interrupted)")
    result = from_kernel(out, R + 1 - extra_size(nm, "strobe"))
    result.update(chaos(spec, rows, out))  # the period, Floquet-confirmed with floquet
    spectral = spectral_reductions(out.tips, nm, result["period"])
    result["spectrum"] = spectral["spectrum"]
    result["noise_fraction"] = spectral["noise_fraction"]
    result["dominant_frequency"] = spectral["dominant_order"] * rows[:, PARAM.omega]
    out_of_range(nm, rows, out.tips, result)
    if nm.refine:  # the same points at Δt_p/2 (and /4): behaviour or numerical noise?
        from sweep.engine.refinement import refine, refined

        result.update(refined(nm, result, refine(spec, rows, out, kernel, flag), out, rows))
    result["regime"] = verdict.regime(result)
    return result


# the map variables computed from squares of the tip: NaN where those left float64's range
SQUARED = ("tip_rms", "spectrum", "dominant_frequency", "noise_fraction")


def out_of_range(nm: dict, rows: np.ndarray, tips: np.ndarray, result: dict) -> None:
    """Give status OUT_OF_RANGE, and NaN in :data:`SQUARED`, to the points whose state stayed
    finite but whose tip's squares float64 cannot hold (``stability.squares_out_of_range``
    over the window's steps): E 1e155 gave tip_rms inf, ω 1e12 (a tip of 3e-197) tip_rms 0
    and dominant frequency 0, each with status ok. The kernel's own sums cannot be scaled
    afterwards, so the status says what is lost and the other numbers are kept."""
    codes = result["status"]
    live = ~np.isin(codes, status.FATAL)
    if not live.any():
        return
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        sampled = np.abs(tips).max(axis=1) if tips.shape[1] else np.zeros(tips.shape[0])
        peak = np.fmax(sampled, result["tip_amplitude"])
        # the kernel sums tip² over every step of the window, the FFT over its samples
        steps = nm.record_periods * 2.0 * np.pi / rows[:, PARAM.omega] / result["time_step"]
        terms = np.fmax(steps, tips.shape[1])
    bad = squares_out_of_range(peak, terms) | ~np.isfinite(result["tip_amplitude"])
    for name in SQUARED:
        values = result[name]
        bad |= ~np.isfinite(values.reshape(values.shape[0], -1)).all(axis=1)
    bad &= live
    if not bad.any():
        return
    for name in (*SQUARED, "tip_amplitude"):
        values = result[name]
        if name == "tip_amplitude":
            values[bad & ~np.isfinite(values)] = np.nan
        else:
            values[bad] = np.nan
    codes[bad] = status.OUT_OF_RANGE


def chaos(spec: SweepSpec, rows: np.ndarray, out: ChunkOutputs) -> dict:
    """The exponents of a chunk's run sorted by decreasing value (with their errors) and,
    with numerics floquet, the Floquet variables and the period they confirm (``floquet``);
    ``period`` from the run's test otherwise."""
    nm = spec.numerics
    got = {"period": out.periods}
    if nm.lyapunov_count:
        order = np.argsort(-out.lyapunov, axis=1, kind="stable")
        got["lyapunov"] = np.take_along_axis(out.lyapunov, order, axis=1)
        got["lyapunov_error"] = np.take_along_axis(out.lyapunov_error, order, axis=1)
    else:
        got["lyapunov"] = got["lyapunov_error"] = np.full((rows.shape[0], 0), np.nan)
    if nm.floquet:
        got.update(floquet(nm, rows, out))
    return got


def floquet(nm: dict, rows: np.ndarray, out: ChunkOutputs) -> dict:
    """The leading Floquet multiplier μ (modulus, argument) of each point found periodic
    (period n ≥ 1, steady, status not fatal) on its true period, and the residual of its
    fixed point: Newton on its n-period stroboscopic map from the window's final state,
    restarted at drive phase 0 (``sweep.periodic.floquet``, numerics §9–11); ``period`` corrected
    where
    the n-period orbit is unstable and the 2n-period one is the point's. NaN where not
    periodic or where Newton does not converge (the residual says how far it got)."""
    n = rows.shape[0]
    modulus, argument, residual = np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan)
    periods = out.periods.copy()
    M = nm.M
    for p in range(n):
        period = int(out.periods[p])
        if period < 1 or out.codes[p] in status.FATAL:
            continue
        dt = float(out.time_step[p])
        steps = round(2 * np.pi / rows[p, PARAM.omega] / dt)
        # the orbit's map keeps its stiff viscous modes below STIFF_MULTIPLIER (numerics §13)
        steps = max(steps, stiff_steps(rows[p], M, 1))
        dt = 2 * np.pi / rows[p, PARAM.omega] / steps
        numerics = Numerics(M, dt, nm.alpha, params.SCHEMES[nm.scheme],
                            params.FORCINGS[nm.forcing])  # fmt: skip
        z0 = np.concatenate((out.final_beam[p].ravel(), out.final_slider[p]))
        orbit = true_period_orbit(rows[p], numerics, steps, period, z0, nm.period_max)
        if orbit is None:
            continue
        residual[p] = orbit.residual
        if not orbit.converged:
            continue
        lead = orbit.multipliers[0]
        modulus[p], argument[p] = abs(lead), float(np.angle(lead))
        periods[p] = orbit.period
    return {
        "floquet_modulus": modulus,
        "floquet_argument": argument,
        "floquet_residual": residual,
        "period": periods,
    }


def warm_kernels(lyapunov_count: int = 1, rail: bool = False) -> tuple[float, bool]:
    """Compile the sweep's kernels, or load them from Numba's on-disk cache, once: the
    step with tangent lanes (``lyapunov_count`` > 0) or the one without, with the rail's
    terms (``rail``: some point has one, ``SweepSpec.rail``) or without.

    Returns (seconds, loaded_from_cache). A tiny chunk exercises every kernel a sweep
    calls, so no task pays for compilation afterwards; a cold one compiles on two cores
    (``sweep.engine.warmup``).
    """
    import time

    from sweep.engine import warmup

    start = time.perf_counter()
    quick = {"transient_periods": 0, "record_periods": 2, "samples_per_period": 8, "max_order": 2}
    fixed = {"c_r": 1.0} if rail else {}  # any rail term: the step's version with them
    spec = make_spec({"omega": [100.0]}, fixed, {**quick, "lyapunov_count": lyapunov_count})
    tangents = lyapunov_count > 0
    on_disk = warmup.on_disk(tangents, rail)
    cold = contextlib.nullcontext() if on_disk else warmup.compiling(tangents, rail=rail)
    with cold:
        compute_points(spec, spec.points(0, 1), spec.lines(0, 1))
    hits = sum(run_pool.stats.cache_hits.values())
    return time.perf_counter() - start, hits > 0


# The calibration of the expected time (:func:`measure_rate`): a block of the sweep's own
# points spread over its grid, run as the sweep runs them, timed against the estimate's
# count of their steps (every transient at its cap): so the rate carries what the grid's
# points cost (impacts, tangents, Floquet) and how soon they settle, which a rate of fixed
# points missed by 1.5 × on the default grid (its settled points stop their transients
# early). Only where that sample is small against the sweep (at most SAMPLE_SHARE of its
# steps, and MAX_SAMPLE_STEPS); otherwise impacting points of the default sweep's kind,
# repeated for CALIBRATION_SECONDS (their rate is a lower bound on the speed).
SAMPLE_POINTS = 2 * LANES  # fewer leave lanes idle at the end and read the rate low
SAMPLE_SHARE = 0.1
MAX_SAMPLE_STEPS = 5e7
CALIBRATION_GRID = {"omega": [20.0, 35.0, 50.0, 65.0, 80.0, 95.0, 110.0, 120.0]}
CALIBRATION_FIXED = {"m": 1.0, "kappa": 1e5, "d": 0.001, "E": 0.2}
CALIBRATION_SECONDS = 0.3


def _bound_steps(spec: SweepSpec, rows: np.ndarray) -> float:
    """The estimate's steps of ``rows``: every transient at max_transient_periods."""
    nm = spec.numerics
    periods = nm.max_transient_periods + nm.record_periods
    return float(
        total_steps(
            rows, nm.dt, nm.samples_per_period, nm.M, nm.max_contact_resolution,
            periods,
        ).sum()
    )  # fmt: skip


def measure_rate(spec: SweepSpec) -> float:
    """This machine's point-steps per second on one core for ``spec``'s sweep, counted as
    its estimate counts them (``limits.SweepEstimate.point_steps``), the kernels warm:
    what the sweep's expected time divides by (module comment above)."""
    import time

    n = spec.n_points
    flat = np.unique(np.linspace(0, n - 1, min(n, SAMPLE_POINTS)).round().astype(np.int64))
    rows = np.concatenate([spec.points(int(i), int(i) + 1) for i in flat])
    bound = _bound_steps(spec, rows)
    small = bound <= min(MAX_SAMPLE_STEPS, SAMPLE_SHARE * spec.estimate.point_steps)
    if n > SAMPLE_POINTS and small:
        start = time.perf_counter()
        compute_points(spec, rows)
        return bound / max(time.perf_counter() - start, 1e-9)
    return _calibration_rate(spec.numerics.lyapunov_count, spec.numerics.M)


def _calibration_rate(lyapunov_count: int, M: int) -> float:
    """Point-steps per second of the calibration points (module comment above)."""
    import time

    numerics = {
        "M": M, "transient_periods": 4, "max_transient_periods": 4, "record_periods": 4,
        "lyapunov_count": lyapunov_count,
    }  # fmt: skip
    spec = make_spec(CALIBRATION_GRID, CALIBRATION_FIXED, numerics)
    rows, lines = spec.points(0, spec.n_points), spec.lines(0, spec.n_points)
    steps = 0.0
    start = time.perf_counter()
    while True:
        compute_points(spec, rows, lines)
        steps += spec.estimate.point_steps  # exact here: every transient at its cap
        elapsed = time.perf_counter() - start
        if elapsed >= CALIBRATION_SECONDS:
            return steps / elapsed


# the key of a task's result that says which code computed it (``sweep.store.code.identity``)
CODE_KEY = "__code__"


def compute_chunk(spec_json: str, start: int, stop: int, run_token: str = "") -> dict:
    """Task body: rebuild the spec from its JSON, compute points start … stop−1.

    ``run_token`` names the sweep's stop flag in :data:`STOP_FLAGS` (if this task runs in
    the sweep's own process). The result holds, under :data:`CODE_KEY`, the code hash of the
    process that ran it: the client refuses results of other code (``sweep.engine``).
    """
    import numba

    numba.set_num_threads(1)  # one core per task: dask already runs tasks in parallel
    spec = spec_from_json(spec_json)
    result = compute_points(
        spec, spec.points(start, stop), spec.lines(start, stop), None, STOP_FLAGS.get(run_token)
    )
    result[CODE_KEY] = code.identity()
    return result
