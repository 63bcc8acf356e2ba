"""One chunk of sweep points in one Numba call: transient, recorded window, reductions.

Each point runs ``transient_periods`` drive periods, then records ``record_periods`` more
(a whole number, so the drive harmonics fall on FFT bins: NOTES §8). Its step is the
largest Δt_p ≤ dt that puts ``samples_per_period`` tip samples, and whole steps, in one
period 2π/ω, so stroboscopic samples are exact. Nothing of the trajectory is kept but the
tip samples of the window (the caller turns them into a spectrum) and the summaries below.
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
def run_chunk(points, fixed, M, scheme, forcing, alpha, dt, transient_periods, record_periods,
              samples_per_period, period_max, period_tol, max_resolution,
              tips, summary, strobe, periods, codes):  # fmt: skip
    """Run every point of a chunk; write the outputs row by row (one row per point).

    points: (n, 4) of (omega, m, kappa, d); fixed: (E, g1, g2, x0, xdot0, a2).
    Outputs: tips (n, record_periods·samples_per_period) tip samples of the window;
    summary (n, N_SUMMARY); strobe (n, record_periods + 1, 3); periods (n,); codes (n,).
    A point with a fatal status gets NaN summaries and period −1.
    """
    E, g1, g2, x0, xdot0, a2 = fixed[0], fixed[1], fixed[2], fixed[3], fixed[4], fixed[5]
    S = samples_per_period
    n_samples = record_periods * S
    rows = np.empty((n_samples, hht.N_FIELDS))
    first = np.empty(hht.N_FIELDS)
    no_snaps = np.empty((0, M + 1))
    no_row = np.empty(0)
    no_samples = np.empty((0, hht.N_FIELDS))
    scratch_a = np.empty(M)
    scratch_b = np.empty(M)
    scale = np.empty(N_STROBE_COMPONENTS)
    for p in range(points.shape[0]):
        omega, m, kappa, d = points[p, 0], points[p, 1], points[p, 2], points[p, 3]
        dtp, steps = point_time_step(omega, dt, S, kappa, m, M, max_resolution)
        k, lu, w, fa, fb, st, u, v, a = hht.prepare(
            M, a2, d, m, kappa, g1, g2, E, omega, x0, xdot0, alpha, dtp, scheme, forcing
        )
        code = hht.advance(k, st, u, v, a, lu, w, fa, fb, transient_periods * steps, steps,
                           no_samples, no_snaps, hht.new_stats(), False)  # fmt: skip
        stats = hht.new_stats()
        x_start = st[hht.S_X]
        hht.sample_state(k, st, u, v, a, fa, fb, False, first, no_row, scratch_a, scratch_b)
        if code not in (status.NONFINITE, status.STAGGERED_UNSTABLE):
            code2 = hht.advance(k, st, u, v, a, lu, w, fa, fb, n_samples * (steps // S),
                                steps // S, rows, no_snaps, stats, False)  # fmt: skip
            if code2 != status.OK:
                code = code2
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
            continue

        window = record_periods * 2.0 * math.pi / omega
        n_steps = stats[hht.T_STEPS]
        summary[p, R_TIP_AMPLITUDE] = 0.5 * (stats[hht.T_TIP_MAX] - stats[hht.T_TIP_MIN])
        summary[p, R_TIP_RMS] = math.sqrt(stats[hht.T_TIP_SQ] / n_steps)
        summary[p, R_SLIDER_RANGE] = stats[hht.T_X_MAX] - stats[hht.T_X_MIN]
        summary[p, R_SLIDER_DRIFT] = (st[hht.S_X] - x_start) / window
        summary[p, R_IMPACTS_PER_PERIOD] = stats[hht.T_IMPACTS] / record_periods
        summary[p, R_CONTACT_FRACTION] = stats[hht.T_CONTACT_STEPS] / n_steps
        summary[p, R_MAX_PENETRATION] = stats[hht.T_MAX_PEN]
        summary[p, R_MAX_CONTACT_FORCE] = stats[hht.T_MAX_FC]

        # stroboscopic samples at the period boundaries t_start + jP, j = 0 … record_periods
        strobe[p, 0, 0] = first[hht.F_TIP]
        strobe[p, 0, 1] = first[hht.F_TIP_VEL]
        strobe[p, 0, 2] = first[hht.F_TIP] - first[hht.F_SLIDER]
        for j in range(1, record_periods + 1):
            row = rows[j * S - 1]
            strobe[p, j, 0] = row[hht.F_TIP]
            strobe[p, j, 1] = row[hht.F_TIP_VEL]
            strobe[p, j, 2] = row[hht.F_TIP] - row[hht.F_SLIDER]
        # tip samples t_start + iP/S, i = 0 … n_samples − 1: exactly record_periods periods
        tips[p, 0] = first[hht.F_TIP]
        for i in range(1, n_samples):
            tips[p, i] = rows[i - 1, hht.F_TIP]
        # scales for the period test: ranges over the window's samples
        for c in range(N_STROBE_COMPONENTS):
            scale[c] = 0.0
        lo0, hi0 = first[hht.F_TIP], first[hht.F_TIP]
        lo1, hi1 = first[hht.F_TIP_VEL], first[hht.F_TIP_VEL]
        gap0 = first[hht.F_TIP] - first[hht.F_SLIDER]
        lo2, hi2 = gap0, gap0
        for i in range(n_samples):
            t0, t1 = rows[i, hht.F_TIP], rows[i, hht.F_TIP_VEL]
            t2 = t0 - rows[i, hht.F_SLIDER]
            lo0, hi0 = min(lo0, t0), max(hi0, t0)
            lo1, hi1 = min(lo1, t1), max(hi1, t1)
            lo2, hi2 = min(lo2, t2), max(hi2, t2)
        scale[0] = max(hi0 - lo0, 1e-12)
        scale[1] = max(hi1 - lo1, 1e-12)
        scale[2] = max(hi2 - lo2, 1e-12)
        periods[p] = detect_period(strobe[p], scale, period_max, period_tol)
