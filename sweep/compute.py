"""One chunk of grid points: the Numba kernel, then the spectral reductions right after it.

This is the function a dask task runs; it takes the spec's JSON (small, picklable) and a
range of flat point numbers, and returns only per-point summaries.
"""

from __future__ import annotations

import numpy as np

from kernels import cancel, hht, status, window
from kernels.batch import run_chunk_batched
from kernels.constants import prepare, restart
from kernels.containers import (
    COLUMN,
    PARAM,
    ChunkConfig,
    ChunkOutputs,
    Lines,
    Numerics,
    Record,
    Starts,
    new_stats,
    no_events,
)
from kernels.layout import LANES
from kernels.reduce import point_model, run_chunk
from kernels.tangent import identity_tangents, jacobian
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
        step_divisor=1,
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
    config = chunk_config(spec)
    if kernel(rows, config, lines, starts, out, flag):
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
    if nm["floquet"]:
        result["floquet_modulus"], result["floquet_argument"] = floquet(spec, rows, result)
    if nm["refine"]:  # the same points again at Δt_p/2: behaviour or numerical noise?
        fine = window.chunk_outputs(n, R, S, M, nm["lyapunov_count"])
        if kernel(rows, config._replace(step_divisor=2), lines, starts, fine, flag):
            raise Cancelled("the chunk was stopped part-way (the sweep was interrupted)")
        result.update(refined(nm, out, fine))
    return result


def refined(nm: dict, out: ChunkOutputs, fine: ChunkOutputs) -> dict:
    """The refined run's amplitude, period and leading exponent, and ``dt_sensitive``: 1
    where the amplitude moves by more than refine_tol (relative), the period changes, the
    leading exponent changes sign, or only one of the two runs failed."""
    amp, amp2 = out.tip_amplitude, fine.tip_amplitude
    with np.errstate(invalid="ignore", divide="ignore"):
        moved = np.abs(amp2 - amp) > nm["refine_tol"] * np.abs(amp)
    sensitive = moved | (out.periods != fine.periods)
    sensitive |= np.isnan(amp) != np.isnan(amp2)
    lam = out.lyapunov[:, 0] if nm["lyapunov_count"] else np.full(amp.shape, np.nan)
    lam2 = fine.lyapunov[:, 0] if nm["lyapunov_count"] else np.full(amp.shape, np.nan)
    sensitive |= (np.sign(lam) != np.sign(lam2)) & np.isfinite(lam) & np.isfinite(lam2)
    return {
        "refined_tip_amplitude": amp2,
        "refined_period": fine.periods,
        "refined_lyapunov": lam2,
        "dt_sensitive": sensitive.astype(np.int8),
    }


def floquet(spec: SweepSpec, rows: np.ndarray, result: dict) -> tuple[np.ndarray, np.ndarray]:
    """The leading Floquet multiplier μ (modulus, argument) of each point found periodic
    (period n ≥ 1, steady, status not fatal): the eigenvalues of the Jacobian of its
    n-period stroboscopic map, by the tangent map over n periods from the window's final
    state, restarted at drive phase 0 as a continuation would (NOTES §9–10). NaN elsewhere.
    Redundant directions of the HHT state give multipliers near 0: the largest |μ| is the
    orbit's."""
    nm = spec.numerics
    n = rows.shape[0]
    modulus, argument = np.full(n, np.nan), np.full(n, np.nan)
    for p in range(n):
        period = int(result["period"][p])
        if period < 1 or result["status"][p] in status.FATAL:
            continue
        dt = float(result["time_step"][p])
        steps = round(2 * np.pi / rows[p, PARAM.omega] / dt)
        numerics = Numerics(nm["M"], dt, nm["alpha"], params.SCHEMES[nm["scheme"]],
                            params.FORCINGS[nm["forcing"]])  # fmt: skip
        k, factors, state = prepare(point_model(rows[p]), numerics)
        state = restart(
            k, state, result["final_u"][p], result["final_v"][p], result["final_a"][p],
            result["final_x"][p], result["final_xdot"][p], result["final_xddot"][p],
            result["final_contact_force"][p],
        )  # fmt: skip
        tangents = identity_tangents(nm["M"], period * steps)
        record = Record(
            steps, np.empty((0, len(COLUMN))), np.empty((0, nm["M"] + 1)), False, *no_events()
        )
        _, _, code = hht.advance(k, factors, state, period * steps, record, new_stats(), tangents)
        if code in status.FATAL:
            continue
        mu = np.linalg.eigvals(jacobian(tangents))
        lead = mu[int(np.argmax(np.abs(mu)))]
        modulus[p], argument[p] = abs(lead), float(np.angle(lead))
    return modulus, argument


def warm_kernels(lyapunov_count: int = 1) -> tuple[float, bool]:
    """Compile the sweep's kernels, or load them from Numba's on-disk cache, once: the
    step with tangent lanes (``lyapunov_count`` > 0) or the one without.

    Returns (seconds, loaded_from_cache). A tiny chunk exercises every kernel a sweep
    calls, so no task pays for compilation afterwards.
    """
    import time

    start = time.perf_counter()
    quick = {"transient_periods": 0, "record_periods": 2, "samples_per_period": 8, "max_order": 2}
    spec = make_spec({"omega": [100.0]}, {}, {**quick, "lyapunov_count": lyapunov_count})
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
