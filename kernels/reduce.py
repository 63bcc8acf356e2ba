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
from kernels.batch import LANES, point_time_step, run_block

# --- summary columns per point ------------------------------------------------------------
R_TIP_AMPLITUDE, R_TIP_RMS, R_SLIDER_RANGE, R_SLIDER_DRIFT = 0, 1, 2, 3
R_IMPACTS_PER_PERIOD, R_CONTACT_FRACTION, R_MAX_PENETRATION, R_MAX_CONTACT_FORCE = 4, 5, 6, 7
R_TIME_STEP, R_CONTACT_RESOLUTION = 8, 9
N_SUMMARY = 10

# stroboscopic components compared by the period detector: tip, tip velocity, gap u₀ − x
N_STROBE_COMPONENTS = 3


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
def finish_point(p, point, M, dtp, code, stats, x_start, x_end, window_samples, record_periods,
                 S, period_max, period_tol, tips, summary, strobe, periods, codes):  # fmt: skip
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
        values = (window_samples[i, 0], window_samples[i, 1],
                  window_samples[i, 0] - window_samples[i, 2])  # fmt: skip
        for c in range(N_STROBE_COMPONENTS):
            lo[c] = min(lo[c], values[c])
            hi[c] = max(hi[c], values[c])
    for c in range(N_STROBE_COMPONENTS):
        scale[c] = max(hi[c] - lo[c], 1e-12)
    periods[p] = detect_period(strobe[p], scale, period_max, period_tol)


@njit(nogil=True, cache=True)
def run_chunk(points, fixed, M, scheme, forcing, alpha, dt, transient_periods, record_periods,
              samples_per_period, period_max, period_tol, max_resolution,
              tips, summary, strobe, periods, codes):  # fmt: skip
    """Run every point of a chunk one after the other with the single-run kernel.

    points: (n, 4) of (omega, m, kappa, d); fixed: (E, g1, g2, x0, xdot0, a2).
    Outputs: tips (n, record_periods·samples_per_period) tip samples of the window;
    summary (n, N_SUMMARY); strobe (n, record_periods + 1, 3); periods (n,); codes (n,).
    The reference for :func:`run_chunk_batched`, which gives the same bits faster.
    """
    E, g1, g2, x0, xdot0, a2 = fixed[0], fixed[1], fixed[2], fixed[3], fixed[4], fixed[5]
    S = samples_per_period
    n_samples = record_periods * S
    rows = np.empty((n_samples, hht.N_FIELDS))
    first = np.empty(hht.N_FIELDS)
    window_samples = np.empty((n_samples + 1, 3))
    no_snaps = np.empty((0, M + 1))
    no_row = np.empty(0)
    no_samples = np.empty((0, hht.N_FIELDS))
    scratch_a = np.empty(M)
    scratch_b = np.empty(M)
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
        window_samples[0, 0] = first[hht.F_TIP]
        window_samples[0, 1] = first[hht.F_TIP_VEL]
        window_samples[0, 2] = first[hht.F_SLIDER]
        for i in range(n_samples):
            window_samples[i + 1, 0] = rows[i, hht.F_TIP]
            window_samples[i + 1, 1] = rows[i, hht.F_TIP_VEL]
            window_samples[i + 1, 2] = rows[i, hht.F_SLIDER]
        finish_point(p, points[p], M, dtp, code, stats, x_start, st[hht.S_X], window_samples,
                     record_periods, S, period_max, period_tol, tips, summary, strobe, periods,
                     codes)  # fmt: skip


@njit(nogil=True, cache=True)
def total_steps(points, dt, S, M, max_resolution, periods):
    """Steps each point needs (its Δt_p and whole periods), to group similar lanes."""
    out = np.empty(points.shape[0], dtype=np.int64)
    for p in range(points.shape[0]):
        _, steps = point_time_step(points[p, 0], dt, S, points[p, 2], points[p, 1], M,
                                   max_resolution)  # fmt: skip
        out[p] = periods * steps
    return out


@njit(nogil=True, cache=True)
def run_chunk_batched(points, fixed, M, scheme, forcing, alpha, dt, transient_periods,
                      record_periods, samples_per_period, period_max, period_tol, max_resolution,
                      tips, summary, strobe, periods, codes):  # fmt: skip
    """:func:`run_chunk` with the points advanced ``batch.LANES`` at a time in lockstep.

    Points are grouped by their number of steps (longest first), so the lanes of a block
    finish together; a short last block repeats its last point. Every output is bitwise
    that of :func:`run_chunk`.
    """
    n = points.shape[0]
    S = samples_per_period
    n_samples = record_periods * S
    order = np.argsort(-total_steps(points, dt, S, M, max_resolution,
                                    transient_periods + record_periods), kind="mergesort")  # fmt: skip
    block = np.empty((LANES, 4))
    samples = np.empty((LANES, n_samples + 1, 3))
    stats = np.empty((LANES, hht.N_STATS))
    x_start = np.empty(LANES)
    x_end = np.empty(LANES)
    block_codes = np.empty(LANES, dtype=np.int8)
    dtp = np.empty(LANES)
    for b0 in range(0, n, LANES):
        count = min(LANES, n - b0)
        for l in range(LANES):
            block[l] = points[order[b0 + min(l, count - 1)]]
        run_block(block, fixed, M, scheme, forcing, alpha, dt, transient_periods,
                  record_periods, S, max_resolution, samples, stats, x_start, x_end,
                  block_codes, dtp)  # fmt: skip
        for l in range(count):
            p = order[b0 + l]
            finish_point(p, points[p], M, dtp[l], block_codes[l], stats[l], x_start[l],
                         x_end[l], samples[l], record_periods, S, period_max, period_tol,
                         tips, summary, strobe, periods, codes)  # fmt: skip
