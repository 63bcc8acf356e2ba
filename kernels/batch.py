"""Sweep points in blocks of LANES advanced in lockstep (``kernels.block``), as a lane pool.

``run_chunk_batched`` is ``reduce.run_chunk`` with the points advanced LANES at a time by
:func:`kernels.block.step`, bitwise the same (``tests/test_batch.py``). Each lane has its own
constants and its own UL factors of S (points differ in Δt_p and d), so a block may mix any
(ω, m, κ, d). Points need different numbers of steps (Δt_p depends on ω), so the lanes form
a pool: a lane whose point is done is reduced and refilled with the next point at once. That
bookkeeping (window starts, samples, ends, refills) runs between blocks of steps inside
which no lane needs it.
"""

import math

import numpy as np
from numba import njit

from kernels import cancel, hht, status
from kernels.block import (
    H_BAD,
    H_COS,
    H_FC,
    H_GOLD,
    H_K,
    H_P2OLD,
    H_SIN,
    H_STATS,
    H_X,
    H_XA,
    H_XD,
    H_XPREV,
    LANES,
    N_HEADER,
    NV,
    V_A,
    V_F,
    V_FA,
    V_FB,
    V_U,
    V_V,
    V_W,
    step,
)
from kernels.window import finish_point, point_time_step, total_steps

# per-lane bookkeeping of the pool: integer rows, then float rows
LN_POINT, LN_N, LN_N1, LN_TOTAL, LN_EVERY, LN_COUNTDOWN, LN_WRITTEN, LN_CODE = range(8)
N_LANE_INT = 8
LF_DT, LF_XSTART = 0, 1
N_LANE_FLOAT = 2


# error_model="numpy": idle lanes (no point left for them) hold zeros and divide by a zero
# Δt; IEEE inf/NaN there is harmless and ignored, and no per-division check is compiled in.
@njit(nogil=True, cache=True, error_model="numpy")
def run_chunk_batched(
    points,
    fixed,
    M,
    scheme,
    forcing,
    alpha,
    dt,
    transient_periods,
    record_periods,
    S,
    period_max,
    period_tol,
    max_resolution,
    tips,
    summary,
    strobe,
    periods,
    codes,
    stop,
):
    """``reduce.run_chunk`` with LANES points advanced in lockstep, bitwise the same.

    A pool of LANES lanes: each takes the next point (longest first), and when its point's
    window ends the lane is reduced (``window.finish_point``) and refilled, so lanes never
    wait for each other; only the last points of a chunk leave lanes idle.
    points: (n, 4) of (omega, m, kappa, d); fixed: (E, g1, g2, x0, xdot0, a2); outputs as
    ``reduce.run_chunk``. ``stop`` is a ``kernels.cancel`` flag, read between blocks of
    steps: returns 1 if it stopped the chunk part-way (the outputs are then incomplete), 0
    when every point is done.
    """
    L = LANES  # a compile-time constant: each lane loop below is one vector
    E, g1, g2, a2 = fixed[0], fixed[1], fixed[2], fixed[5]
    staggered = scheme == hht.SCHEME_STAGGERED
    n_samples = record_periods * S
    # 64-byte aligned: every lane group is then one cache line, and a store of row i is
    # forwarded whole to the load of it in row i+1 of the banded solve (25 % faster here)
    size = (N_HEADER + NV * M) * L
    raw = np.zeros(size + 8)
    first = ((-raw.ctypes.data) % 64) // 8
    B = raw[first : first + size]
    NB = N_HEADER * L  # offset of node 0
    order = np.argsort(
        -total_steps(points, dt, S, M, max_resolution, transient_periods + record_periods),
        kind="mergesort",
    )
    counters = np.zeros((N_LANE_INT, L), dtype=np.int64)  # per-lane counters, rows LN_*
    counters[LN_POINT] = -1
    lane_f = np.zeros((N_LANE_FLOAT, L))  # per-lane Δt_p and slider at the window's start
    lane_point, n_lane, n1, total, every, countdown, written, lane_code, lane_dt, x_start = (
        _lane_rows(counters, lane_f)
    )
    config = (M, scheme, forcing, alpha, dt, transient_periods, record_periods, S, max_resolution)
    out = (tips, summary, strobe, periods, codes)
    samples = np.zeros((L, n_samples + 1, 3))
    stats = np.empty(hht.N_STATS)
    next_point = 0
    f_lo = M - 2 if forcing == hht.FORCING_CONSISTENT else 0
    while True:
        if cancel.raised(stop):
            return 1
        # per-lane bookkeeping after the last step: end of transient, samples, end of the
        # window; a lane that is done (or has never run) is reduced and takes the next point
        busy = 0
        for l in range(L):
            n = n_lane[l]
            done = False
            if lane_point[l] < 0:
                pass
            elif B[H_BAD * L + l] != 0.0:
                lane_code[l] = status.NONFINITE
                done = True
            else:
                if n == n1[l]:
                    if _too_deep(B, l, g1, g2):
                        lane_code[l] = status.DEEP_PENETRATION
                    _start_window(B, NB, l, samples, x_start, written)
                elif n > n1[l]:
                    countdown[l] -= 1
                    if countdown[l] == 0:
                        countdown[l] = every[l]
                        j = written[l]
                        samples[l, j, 0] = B[NB + V_U * L + l]
                        samples[l, j, 1] = B[NB + V_V * L + l]
                        samples[l, j, 2] = B[H_X * L + l]
                        written[l] = j + 1
                if n == total[l]:
                    if _too_deep(B, l, g1, g2):
                        lane_code[l] = status.DEEP_PENETRATION  # the window's own verdict
                    done = True
            if done:
                p = lane_point[l]
                for c in range(hht.N_STATS):
                    stats[c] = B[(H_STATS + c) * L + l]
                finish_point(
                    p,
                    points[p],
                    M,
                    lane_dt[l],
                    lane_code[l],
                    stats,
                    x_start[l],
                    B[H_X * L + l],
                    samples[l],
                    record_periods,
                    S,
                    period_max,
                    period_tol,
                    tips,
                    summary,
                    strobe,
                    periods,
                    codes,
                )
            if done or (lane_point[l] < 0 and next_point < points.shape[0]):
                next_point, started = _fill_lane(
                    B,
                    NB,
                    l,
                    points,
                    order,
                    next_point,
                    fixed,
                    config,
                    counters,
                    lane_f,
                    samples,
                    out,
                )
                busy += started
            elif lane_point[l] >= 0:
                busy += 1
        if busy == 0:
            return 0

        # steps every lane can take before it next needs the bookkeeping above: to its
        # window's start, its next sample (the window's end is one) or its next resync
        k = hht.PHASE_RESYNC
        for l in range(L):
            if lane_point[l] >= 0:
                n = n_lane[l]
                ahead = n1[l] - n if n < n1[l] else countdown[l]
                k = min(k, ahead, hht.PHASE_RESYNC - n % hht.PHASE_RESYNC)
        for l in range(L):
            if lane_point[l] >= 0 and n_lane[l] >= n1[l]:
                countdown[l] -= k - 1  # the bookkeeping takes the last one
        for s in range(k):
            step(B, M, E, a2, alpha, g1, g2, staggered, f_lo, n_lane, k if s == k - 1 else 0)
        for l in range(L):
            n_lane[l] += k


@njit(nogil=True, cache=True)
def _fill_lane(B, NB, l, points, order, next_point, fixed, config, counters, lane_f, samples, out):
    """Load the next point into lane ``l`` (NOTES §3 initial state, as hht.prepare).

    Points the staggered scheme refuses are reduced at once and skipped. Returns
    (next_point, 1 if the lane now runs a point else 0).
    """
    L = LANES
    E, g1, g2, x0, xdot0, a2 = fixed[0], fixed[1], fixed[2], fixed[3], fixed[4], fixed[5]
    M, scheme, forcing, alpha, dt, transient_periods, record_periods, S, max_resolution = config
    tips, summary, strobe, periods, codes = out
    lane_point, n_lane, n1, total, every, countdown, written, lane_code, lane_dt, x_start = (
        _lane_rows(counters, lane_f)
    )
    while next_point < points.shape[0]:
        p = order[next_point]
        next_point += 1
        omega, m, kappa, d = points[p, 0], points[p, 1], points[p, 2], points[p, 3]
        dtp, steps = point_time_step(omega, dt, S, kappa, m, M, max_resolution)
        if scheme == hht.SCHEME_STAGGERED and dtp >= 2.0 * math.sqrt(m / kappa):
            # as hht.advance: refused, nothing run
            finish_point(
                p,
                points[p],
                M,
                dtp,
                status.STAGGERED_UNSTABLE,
                hht.new_stats(),
                0.0,
                0.0,
                samples[l],
                record_periods,
                S,
                1,
                1e-3,
                tips,
                summary,
                strobe,
                periods,
                codes,
            )
            continue
        k, lu, w, fa, fb, st, u, v, a = hht.prepare(
            M, a2, d, m, kappa, g1, g2, E, omega, x0, xdot0, alpha, dtp, scheme, forcing
        )
        for c in range(hht.N_K):
            B[(H_K + c) * L + l] = k[c]
        for i in range(M):
            o = NB + i * NV * L + l
            B[o + V_U * L], B[o + V_V * L], B[o + V_A * L], B[o + V_W * L] = u[i], v[i], a[i], w[i]
            for c in range(5):
                B[o + (V_F + c) * L] = lu[c, i]
            B[o + V_FA * L], B[o + V_FB * L] = fa[i], fb[i]
        B[H_X * L + l], B[H_XD * L + l] = st[hht.S_X], st[hht.S_XD]
        B[H_XA * L + l], B[H_FC * L + l] = st[hht.S_XA], st[hht.S_FC]
        B[H_XPREV * L + l] = st[hht.S_XPREV]
        B[H_COS * L + l], B[H_SIN * L + l] = st[hht.S_COS], st[hht.S_SIN]
        B[H_GOLD * L + l], B[H_P2OLD * L + l] = st[hht.S_GOLD], st[hht.S_P2OLD]
        B[H_BAD * L + l] = 0.0
        _reset_stats(B, l)
        lane_point[l] = p
        n_lane[l] = 0
        n1[l] = transient_periods * steps
        total[l] = n1[l] + record_periods * steps
        every[l] = steps // S
        countdown[l] = every[l]
        lane_code[l] = status.OK
        lane_dt[l] = dtp
        if n1[l] == 0:
            _start_window(B, NB, l, samples, x_start, written)
        return next_point, 1
    lane_point[l] = -1
    return next_point, 0


@njit(nogil=True, cache=True, inline="always")
def _lane_rows(counters, lane_f):
    """The pool's per-lane rows, views in the order of LN_* then LF_*."""
    return (
        counters[LN_POINT],
        counters[LN_N],
        counters[LN_N1],
        counters[LN_TOTAL],
        counters[LN_EVERY],
        counters[LN_COUNTDOWN],
        counters[LN_WRITTEN],
        counters[LN_CODE],
        lane_f[LF_DT],
        lane_f[LF_XSTART],
    )


@njit(nogil=True, cache=True)
def _reset_stats(B, l):
    fresh = hht.new_stats()
    for c in range(hht.N_STATS):
        B[(H_STATS + c) * LANES + l] = fresh[c]


@njit(nogil=True, cache=True)
def _too_deep(B, l, g1, g2):
    stats = np.empty(hht.N_STATS)
    for c in range(hht.N_STATS):
        stats[c] = B[(H_STATS + c) * LANES + l]
    return hht.too_deep(stats, B[(H_K + hht.K_KAPPA) * LANES + l], g1, g2)


@njit(nogil=True, cache=True)
def _start_window(B, NB, l, samples, x_start, written):
    """The window's first sample and fresh statistics for lane ``l``."""
    L = LANES
    samples[l, 0, 0] = B[NB + V_U * L + l]
    samples[l, 0, 1] = B[NB + V_V * L + l]
    samples[l, 0, 2] = B[H_X * L + l]
    written[l] = 1
    x_start[l] = B[H_X * L + l]
    _reset_stats(B, l)
