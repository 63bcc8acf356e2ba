"""One chunk of grid points: the Numba kernel, then the spectral reductions right after it.

This is the function a dask task runs; it takes the spec's JSON (small, picklable) and a
range of flat point numbers, and returns only per-point summaries.
"""

from __future__ import annotations

import numpy as np

from kernels import cancel, reduce, window
from sweep import params
from sweep.grid import SweepSpec, make_spec
from sweep.limits import NO_LIMITS


class Cancelled(Exception):
    """A chunk stopped part-way because its sweep was interrupted; nothing of it is kept."""


# Stop flags of the sweeps running in this process, by run token (``engine.run`` makes one
# per sweep). A task in a thread of the in-process cluster finds its sweep's flag here and
# its kernel returns within a block of steps of Ctrl-C; a task in another process finds
# none and runs to the end (its client no longer waits for it).
STOP_FLAGS: dict[str, np.ndarray] = {}

SUMMARY_COLUMNS = {
    "tip_amplitude": window.R_TIP_AMPLITUDE,
    "tip_rms": window.R_TIP_RMS,
    "slider_range": window.R_SLIDER_RANGE,
    "slider_drift": window.R_SLIDER_DRIFT,
    "impacts_per_period": window.R_IMPACTS_PER_PERIOD,
    "contact_fraction": window.R_CONTACT_FRACTION,
    "max_penetration": window.R_MAX_PENETRATION,
    "max_contact_force": window.R_MAX_CONTACT_FORCE,
    "time_step": window.R_TIME_STEP,
    "contact_resolution": window.R_CONTACT_RESOLUTION,
}


def spectral_reductions(tips: np.ndarray, record_periods: int, max_order: int) -> dict:
    """Spectrum on frequency/ω, its dominant line and the broadband (noise) fraction.

    Bin j of the window's FFT is the harmonic order j/record_periods. Each point's row is
    transformed alone, so results do not depend on how points are chunked.
    """
    n_points, n_samples = tips.shape
    n_keep = max_order * record_periods + 1
    spectrum = np.full((n_points, n_keep), np.nan)
    dominant = np.full(n_points, np.nan)
    noise = np.full(n_points, np.nan)
    half = record_periods // 2  # bins j with j % half == 0 are the multiples of ω/2
    for p in range(n_points):
        row = tips[p]
        if not np.isfinite(row).all():
            continue
        amp = np.abs(np.fft.rfft(row)) / n_samples
        amp[1:] *= 2.0
        if n_samples % 2 == 0:
            amp[-1] /= 2.0  # the Nyquist line is not doubled
        spectrum[p] = amp[:n_keep]
        with np.errstate(over="ignore", invalid="ignore"):  # a tip of 1e200: NaN, no warning
            energy = amp[1:] ** 2
            total = energy.sum()
            j = np.arange(1, amp.size)
            noise[p] = energy[j % half != 0].sum() / total if total > 0 else 0.0
        dominant[p] = (1 + int(np.argmax(energy))) / record_periods if total > 0 else 0.0
    return {"spectrum": spectrum, "dominant_order": dominant, "noise_fraction": noise}


def compute_points(spec: SweepSpec, points: np.ndarray, stop: np.ndarray | None = None) -> dict:
    """Every map variable for the given (omega, m, kappa, d) rows.

    ``stop`` (a ``kernels.cancel`` flag) raised while the kernel runs makes it return early
    and this raise :class:`Cancelled`.
    """
    nm = spec.numerics
    R, S = nm["record_periods"], nm["samples_per_period"]
    n = points.shape[0]
    fixed = np.array([spec.fixed[k] for k in ("E", "g1", "g2", "x0", "xdot0", "a2")])
    tips, summary, strobe, periods, codes = window.chunk_outputs(n, R, S)
    stopped = reduce.run_chunk_batched(
        np.ascontiguousarray(points, dtype=float),
        fixed,
        nm["M"],
        params.SCHEMES[nm["scheme"]],
        params.FORCINGS[nm["forcing"]],
        nm["alpha"],
        nm["dt"],
        nm["transient_periods"],
        R,
        S,
        nm["period_max"],
        nm["period_tol"],
        nm["max_contact_resolution"],
        tips,
        summary,
        strobe,
        periods,
        codes,
        cancel.new_flag() if stop is None else stop,
    )
    if stopped:
        raise Cancelled("the chunk was stopped part-way (the sweep was interrupted)")
    out = {name: summary[:, col].copy() for name, col in SUMMARY_COLUMNS.items()}
    spectral = spectral_reductions(tips, R, nm["max_order"])
    out["spectrum"] = spectral["spectrum"]
    out["noise_fraction"] = spectral["noise_fraction"]
    out["dominant_frequency"] = spectral["dominant_order"] * points[:, 0]
    out["period"] = periods
    out["strobe_tip"] = strobe[:, R + 1 - nm["strobe_count"] :, 0].copy()
    out["status"] = codes
    return out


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
    compute_points(spec, spec.points(0, 1))
    hits = sum(reduce.run_chunk_batched.stats.cache_hits.values())
    return time.perf_counter() - start, hits > 0


def compute_chunk(spec_json: str, start: int, stop: int, run_token: str = "") -> dict:
    """Task body: rebuild the spec from its JSON, compute points start … stop−1.

    ``run_token`` names the sweep's stop flag in :data:`STOP_FLAGS` (if this task runs in
    the sweep's own process).
    """
    import json

    import numba

    numba.set_num_threads(1)  # one core per task: dask already runs tasks in parallel
    data = json.loads(spec_json)
    spec = make_spec(data["grid"], data["fixed"], data["numerics"], NO_LIMITS)  # checked
    return compute_points(spec, spec.points(start, stop), STOP_FLAGS.get(run_token))
