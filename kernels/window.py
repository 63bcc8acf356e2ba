"""The reductions of one sweep point's recorded window, shared by the chunk kernels.

Each point runs ``transient_periods`` drive periods, then records ``record_periods`` more
(a whole number, so the drive harmonics fall on FFT bins: NOTES §8). Its step is the
largest Δt_p ≤ dt that puts ``samples_per_period`` tip samples, and whole steps, in one
period 2π/ω, so stroboscopic samples are exact.
"""

import math

import numpy as np
from numba import njit

from kernels import hht, status

# --- summary columns per point ------------------------------------------------------------
R_TIP_AMPLITUDE, R_TIP_RMS, R_SLIDER_RANGE, R_SLIDER_DRIFT = 0, 1, 2, 3
R_IMPACTS_PER_PERIOD, R_CONTACT_FRACTION, R_MAX_PENETRATION, R_MAX_CONTACT_FORCE = 4, 5, 6, 7
R_TIME_STEP, R_CONTACT_RESOLUTION = 8, 9
N_SUMMARY = 10

# stroboscopic components compared by the period detector: tip, tip velocity, gap u₀ − x
N_STROBE_COMPONENTS = 3


@njit(nogil=True, cache=True)
def point_time_step(omega, dt, samples_per_period, kappa, m, M, max_resolution):
    """(Δt_p, steps per period) for one point: whole steps and samples in 2π/ω.

    With ``max_resolution`` > 0 the step is also small enough that Δt_p·√(κ(2/h + 1/m))
    stays below it (NOTES §8: under-resolved impacts are inaccurate).
    """
    period = 2.0 * math.pi / omega
    limit = dt
    if max_resolution > 0.0:
        limit = min(limit, max_resolution / math.sqrt(kappa * (2.0 * M + 1.0 / m)))
    per_sample = math.ceil(period / (limit * samples_per_period) * (1.0 - 1e-12))
    steps = samples_per_period * max(per_sample, 1)
    return period / steps, steps


@njit(nogil=True, cache=True)
def detect_period(strobe, scale, period_max, tol):
    """Smallest n ≤ period_max with strobe[j] ≈ strobe[j + n] over the window's second half.

    ``strobe`` is (n_periods + 1, 3): tip, tip velocity and gap at each period boundary;
    ``scale`` their ranges over the window; "≈" is within ``tol``·scale in every component.
    Returns 0 when no such n exists (quasi-periodic or chaotic motion).
    """
    n_rows = strobe.shape[0]
    first = (n_rows - 1) // 2
    for n in range(1, period_max + 1):
        if first + n >= n_rows:
            break
        ok = True
        for j in range(first, n_rows - n):
            for c in range(N_STROBE_COMPONENTS):
                if abs(strobe[j, c] - strobe[j + n, c]) > tol * scale[c]:
                    ok = False
                    break
            if not ok:
                break
        if ok:
            return n
    return 0


@njit(nogil=True, cache=True)
def finish_point(
    p,
    point,
    M,
    dtp,
    code,
    stats,
    x_start,
    x_end,
    window_samples,
    record_periods,
    S,
    period_max,
    period_tol,
    tips,
    summary,
    strobe,
    periods,
    codes,
):
    """Reduce one point's recorded window into row ``p`` of the chunk's outputs.

    ``window_samples`` (record_periods·S + 1, 3) holds (tip, tip velocity, slider) at the
    window's start and every period/S after. A fatal status gives NaN and period −1.
    """
    omega, m, kappa = point[0], point[1], point[2]
    resolution = dtp * math.sqrt(kappa * (2.0 * M + 1.0 / m))
    if code == status.OK and resolution > 1.0 and stats[hht.T_CONTACT_STEPS] > 0:
        code = status.UNDER_RESOLVED
    codes[p] = code
    summary[p, R_TIME_STEP] = dtp
    summary[p, R_CONTACT_RESOLUTION] = resolution
    if code in (status.NONFINITE, status.STAGGERED_UNSTABLE):
        for c in range(R_TIME_STEP):
            summary[p, c] = np.nan
        tips[p, :] = np.nan
        strobe[p, :, :] = np.nan
        periods[p] = -1
        return
    window = record_periods * 2.0 * math.pi / omega
    n_steps = stats[hht.T_STEPS]
    summary[p, R_TIP_AMPLITUDE] = 0.5 * (stats[hht.T_TIP_MAX] - stats[hht.T_TIP_MIN])
    summary[p, R_TIP_RMS] = math.sqrt(stats[hht.T_TIP_SQ] / n_steps)
    summary[p, R_SLIDER_RANGE] = stats[hht.T_X_MAX] - stats[hht.T_X_MIN]
    summary[p, R_SLIDER_DRIFT] = (x_end - x_start) / window
    summary[p, R_IMPACTS_PER_PERIOD] = stats[hht.T_IMPACTS] / record_periods
    summary[p, R_CONTACT_FRACTION] = stats[hht.T_CONTACT_STEPS] / n_steps
    summary[p, R_MAX_PENETRATION] = hht.max_penetration(stats, kappa)
    summary[p, R_MAX_CONTACT_FORCE] = hht.max_contact_force(stats)
    n_samples = record_periods * S
    # tip samples t_start + iP/S, i = 0 … n_samples − 1: exactly record_periods periods
    for i in range(n_samples):
        tips[p, i] = window_samples[i, 0]
    # stroboscopic samples at t_start + jP, j = 0 … record_periods: tip, tip velocity, gap
    for j in range(record_periods + 1):
        row = window_samples[j * S]
        strobe[p, j, 0] = row[0]
        strobe[p, j, 1] = row[1]
        strobe[p, j, 2] = row[0] - row[2]
    # scales for the period test: each signal's range over the window's samples
    scale = np.empty(N_STROBE_COMPONENTS)
    lo = np.full(N_STROBE_COMPONENTS, np.inf)
    hi = np.full(N_STROBE_COMPONENTS, -np.inf)
    for i in range(n_samples + 1):
        values = (
            window_samples[i, 0],
            window_samples[i, 1],
            window_samples[i, 0] - window_samples[i, 2],
        )
        for c in range(N_STROBE_COMPONENTS):
            lo[c] = min(lo[c], values[c])
            hi[c] = max(hi[c], values[c])
    for c in range(N_STROBE_COMPONENTS):
        scale[c] = max(hi[c] - lo[c], 1e-12)
    periods[p] = detect_period(strobe[p], scale, period_max, period_tol)


def chunk_outputs(n: int, record_periods: int, samples_per_period: int) -> tuple:
    """(tips, summary, strobe, periods, codes) for n points: what the chunk kernels fill."""
    return (
        np.empty((n, record_periods * samples_per_period)),
        np.empty((n, N_SUMMARY)),
        np.empty((n, record_periods + 1, N_STROBE_COMPONENTS)),
        np.empty(n, dtype=np.int32),
        np.empty(n, dtype=np.int8),
    )


@njit(nogil=True, cache=True)
def total_steps(points, dt, S, M, max_resolution, periods):
    """Steps each point needs (its Δt_p and whole periods), to group similar lanes."""
    out = np.empty(points.shape[0], dtype=np.int64)
    for p in range(points.shape[0]):
        _, steps = point_time_step(
            points[p, 0], dt, S, points[p, 2], points[p, 1], M, max_resolution
        )
        out[p] = periods * steps
    return out
