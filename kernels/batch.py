"""A chunk of sweep points run through ``kernels.block`` eight at a time, as a lane pool.

``run_chunk_batched`` is ``reduce.run_chunk`` with the points advanced LANES at a time by
:func:`kernels.block.step`, bitwise the same (``tests/test_batch.py``). Each lane has its own
constants and its own UL factors of S (points differ in Δt_p and d), so a block may mix any
(ω, m, κ, d). Points need different numbers of steps (Δt_p depends on ω), so the lanes form
a pool: a lane whose point is done is reduced and refilled with the next point at once. That
bookkeeping (window starts, samples, ends, refills) runs between blocks of steps inside
which no lane needs it.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from kernels import cancel, hht, status
from kernels.block import last_step, step
from kernels.constants import prepare
from kernels.containers import (
    FORCING_CONSISTENT,
    SCHEME_STAGGERED,
    Numerics,
    Window,
    new_stats,
    too_deep,
)
from kernels.layout import (
    FIRST_CONSTANT,
    LANES,
    N_HEADER,
    NODE,
    NV,
    ROW,
    buffer_size,
    lane,
    lane_stats,
    set_lane,
    set_lane_stats,
)
from kernels.reduce import point_model
from kernels.window import finish_point, point_time_step, total_steps


class LanePool(NamedTuple):
    """The pool's per-lane bookkeeping, one entry per lane."""

    point: np.ndarray  # the point a lane runs (−1: none)
    n: np.ndarray  # its steps so far
    n1: np.ndarray  # the step its window starts at
    total: np.ndarray  # the step its window ends at
    every: np.ndarray  # steps between its tip samples
    countdown: np.ndarray  # steps to its next sample
    written: np.ndarray  # samples written so far
    code: np.ndarray  # its status
    dt: np.ndarray  # its Δt_p
    x_start: np.ndarray  # the slider at its window's start
    samples: np.ndarray  # (LANES, record_periods·S + 1, 3): tip, tip velocity, slider


@njit(nogil=True, cache=True)
def new_pool(n_samples):
    """An empty pool: no lane runs a point yet."""

    def counters():
        return np.zeros(LANES, dtype=np.int64)

    return LanePool(
        np.full(LANES, -1, dtype=np.int64),
        counters(),
        counters(),
        counters(),
        counters(),
        counters(),
        counters(),
        counters(),
        np.zeros(LANES),
        np.zeros(LANES),
        np.zeros((LANES, n_samples + 1, 3)),
    )


# error_model="numpy": idle lanes (no point left for them) hold zeros and divide by a zero
# Δt; IEEE inf/NaN there is harmless and ignored, and no per-division check is compiled in.
@njit(nogil=True, cache=True, error_model="numpy")
def run_chunk_batched(points, config, out, stop):
    """``reduce.run_chunk`` with LANES points advanced in lockstep, bitwise the same.

    A pool of LANES lanes: each takes the next point (longest first), and when its point's
    window ends the lane is reduced (``window.finish_point``) and refilled, so lanes never
    wait for each other; only the last points of a chunk leave lanes idle. points: (n, 4)
    of (omega, m, kappa, d); config, out: as ``reduce.run_chunk``. ``stop`` is a
    ``kernels.cancel`` flag, read between blocks of steps: returns 1 if it stopped the chunk
    part-way (the outputs are then incomplete), 0 when every point is done.
    """
    L = LANES
    M, S = config.M, config.samples_per_period
    staggered = config.scheme == SCHEME_STAGGERED
    # 64-byte aligned: every lane group is then one cache line, and a store of row i is
    # forwarded whole to the load of it in row i+1 of the banded solve (25 % faster here)
    size = buffer_size(M)
    raw = np.zeros(size + 8)
    first = ((-raw.ctypes.data) % 64) // 8
    B = raw[first : first + size]
    periods = config.transient_periods + config.record_periods
    lengths = total_steps(points, config.dt, S, M, config.max_resolution, periods)
    order = np.argsort(-lengths, kind="mergesort")
    pool = new_pool(config.record_periods * S)
    next_point = 0
    f_lo = M - 2 if config.forcing == FORCING_CONSISTENT else 0
    u_tip, v_tip = (N_HEADER + NODE.u) * L, (N_HEADER + NODE.v) * L
    while True:
        if cancel.raised(stop):
            return 1
        # per-lane bookkeeping after the last step: end of transient, samples, end of the
        # window; a lane that is done (or has never run) is reduced and takes the next point
        busy = 0
        for l in range(L):
            n = pool.n[l]
            done = False
            if pool.point[l] < 0:
                pass
            elif lane(B, ROW.bad, l) != 0.0:
                pool.code[l] = status.NONFINITE
                done = True
            else:
                if n == pool.n1[l]:
                    if _too_deep(B, l):
                        pool.code[l] = status.DEEP_PENETRATION
                    _start_window(B, l, pool)
                elif n > pool.n1[l]:
                    pool.countdown[l] -= 1
                    if pool.countdown[l] == 0:
                        pool.countdown[l] = pool.every[l]
                        j = pool.written[l]
                        pool.samples[l, j, 0] = B[u_tip + l]
                        pool.samples[l, j, 1] = B[v_tip + l]
                        pool.samples[l, j, 2] = lane(B, ROW.x, l)
                        pool.written[l] = j + 1
                if n == pool.total[l]:
                    if _too_deep(B, l):
                        pool.code[l] = status.DEEP_PENETRATION  # the window's own verdict
                    done = True
            if done:
                p = pool.point[l]
                ends = Window(pool.dt[l], pool.code[l], pool.x_start[l], lane(B, ROW.x, l))
                finish_point(p, points[p], config, ends, lane_stats(B, l), pool.samples[l], out)
            if done or (pool.point[l] < 0 and next_point < points.shape[0]):
                next_point, started = _fill_lane(B, l, points, order, next_point, config, pool, out)
                busy += started
            elif pool.point[l] >= 0:
                busy += 1
        if busy == 0:
            return 0

        # steps every lane can take before it next needs the bookkeeping above: to its
        # window's start, its next sample (the window's end is one) or its next resync
        k = hht.PHASE_RESYNC
        for l in range(L):
            if pool.point[l] >= 0:
                n = pool.n[l]
                ahead = pool.n1[l] - n if n < pool.n1[l] else pool.countdown[l]
                k = min(k, ahead, hht.PHASE_RESYNC - n % hht.PHASE_RESYNC)
        for l in range(L):
            if pool.point[l] >= 0 and pool.n[l] >= pool.n1[l]:
                pool.countdown[l] -= k - 1  # the bookkeeping takes the last one
        for _ in range(k - 1):
            step(B, M, staggered, f_lo)
        last_step(B, M, staggered, f_lo, pool.n, k)
        for l in range(L):
            pool.n[l] += k


@njit(nogil=True, cache=True)
def _fill_lane(B, l, points, order, next_point, config, pool, out):
    """Load the next point into lane ``l``: ``constants.prepare``'s constants, factors and state.

    Points the staggered scheme refuses are reduced at once and skipped. Returns
    (next_point, 1 if the lane now runs a point else 0).
    """
    L = LANES
    M, S = config.M, config.samples_per_period
    while next_point < points.shape[0]:
        p = order[next_point]
        next_point += 1
        omega, m, kappa = points[p, 0], points[p, 1], points[p, 2]
        dtp, steps = point_time_step(omega, config.dt, S, kappa, m, M, config.max_resolution)
        if config.scheme == SCHEME_STAGGERED and hht.staggered_refused(dtp, m, kappa):
            # as hht.advance: refused, nothing run
            ends = Window(dtp, status.STAGGERED_UNSTABLE, 0.0, 0.0)
            finish_point(p, points[p], config, ends, new_stats(), pool.samples[l], out)
            continue
        numerics = Numerics(M, dtp, config.alpha, config.scheme, config.forcing)
        k, factors, state = prepare(point_model(points[p], config), numerics)
        for c in range(len(k)):
            set_lane(B, FIRST_CONSTANT + c, l, k[c])
        for i in range(M):
            o = (N_HEADER + i * NV) * L + l
            B[o + NODE.u * L], B[o + NODE.v * L] = state.u[i], state.v[i]
            B[o + NODE.a * L], B[o + NODE.w * L] = state.a[i], factors.w[i]
            for c in range(5):
                B[o + (NODE.f0 + c) * L] = factors.ul[c, i]
            B[o + NODE.fa * L], B[o + NODE.fb * L] = factors.fa[i], factors.fb[i]
        set_lane(B, ROW.x, l, state.x)
        set_lane(B, ROW.xd, l, state.xd)
        set_lane(B, ROW.xa, l, state.xa)
        set_lane(B, ROW.fc, l, state.fc)
        set_lane(B, ROW.xprev, l, state.xprev)
        set_lane(B, ROW.cos, l, state.cos)
        set_lane(B, ROW.sin, l, state.sin)
        set_lane(B, ROW.g_old, l, state.g_old)
        set_lane(B, ROW.p2_old, l, state.p2_old)
        set_lane(B, ROW.bad, l, 0.0)
        set_lane_stats(B, l, new_stats())
        pool.point[l] = p
        pool.n[l] = 0
        pool.n1[l] = config.transient_periods * steps
        pool.total[l] = pool.n1[l] + config.record_periods * steps
        pool.every[l] = steps // S
        pool.countdown[l] = pool.every[l]
        pool.code[l] = status.OK
        pool.dt[l] = dtp
        if pool.n1[l] == 0:
            _start_window(B, l, pool)
        return next_point, 1
    pool.point[l] = -1
    return next_point, 0


@njit(nogil=True, cache=True)
def _too_deep(B, l):
    return too_deep(lane_stats(B, l), lane(B, ROW.kappa, l), lane(B, ROW.g1, l), lane(B, ROW.g2, l))


@njit(nogil=True, cache=True)
def _start_window(B, l, pool):
    """The window's first sample and fresh statistics for lane ``l``."""
    L = LANES
    pool.samples[l, 0, 0] = B[(N_HEADER + NODE.u) * L + l]
    pool.samples[l, 0, 1] = B[(N_HEADER + NODE.v) * L + l]
    pool.samples[l, 0, 2] = lane(B, ROW.x, l)
    pool.written[l] = 1
    pool.x_start[l] = lane(B, ROW.x, l)
    set_lane_stats(B, l, new_stats())
