"""A chunk of sweep points run through ``kernels.block`` eight at a time, as a lane pool.

``run_chunk_batched`` is ``reduce.run_chunk`` with the lines of points advanced LANES at a
time by :func:`kernels.block.step`, bitwise the same (``tests/test_batch.py``). Each lane has
its own constants and its own UL factors of S (points differ in Δt_p and d), so a block may
mix any parameters. Points need different numbers of steps (Δt_p depends on ω, the transient
on how soon a point settles), so the lanes form a pool: a lane whose point is done is reduced
and refilled at once, with the next point of its line (which starts from the state the lane
holds: numerics §10) or the next line. That bookkeeping (stroboscopic samples of the transient,
the steady-state test at the end of each transient block, window starts, samples, ends,
refills) runs between blocks of steps inside which no lane needs it.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from kernels import cancel, hht, status
from kernels.block import last_step, step
from kernels.block_events import event_step, lane_events, redo_events
from kernels.constants import carried_xprev, prepare
from kernels.containers import (
    FORCING_CONSISTENT,
    PARAM,
    SCHEME_STAGGERED,
    Constants,
    Numerics,
    Tangents,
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
from kernels.tangent import new_tangents, renormalise
from kernels.window import (
    N_STROBE_COMPONENTS,
    finish_point,
    lyapunov_exponents,
    point_steps,
    settled,
    total_steps,
)

N_CONSTANTS = len(Constants._fields)


class LanePool(NamedTuple):
    """The pool's per-lane bookkeeping, one entry per lane."""

    point: np.ndarray  # the point a lane runs (−1: none)
    at: np.ndarray  # its place in lines.order
    line_end: np.ndarray  # the end of its line in lines.order
    n: np.ndarray  # its steps so far
    start: np.ndarray  # the step its segment (a transient block or the window) starts at
    end: np.ndarray  # the step it ends at
    window: np.ndarray  # 1 while the segment is the recorded window, 0 in the transient
    steps: np.ndarray  # its steps per drive period
    every: np.ndarray  # steps between its samples (a period in the transient)
    countdown: np.ndarray  # steps to its next sample
    written: np.ndarray  # samples written so far in the segment
    used: np.ndarray  # drive periods of transient so far
    steady: np.ndarray  # 1 once a transient block repeated
    code: np.ndarray  # its status
    dt: np.ndarray  # its Δt_p
    x_start: np.ndarray  # the slider at its window's start
    samples: np.ndarray  # (LANES, record_periods·S + 1, 3): tip, tip velocity, slider
    strobe: np.ndarray  # (LANES, transient_periods + 1, 3): a block's tip, velocity, gap
    lyapunov_sums: np.ndarray  # (LANES, k): Σ log-norms of its tangent vectors (window)
    lyapunov_history: np.ndarray  # (LANES, record_periods, k): the sums after each period
    lyapunov_written: np.ndarray  # (LANES,): rows of it written
    v_scale: np.ndarray  # its tangent norm's velocity weight (kernels.tangent)


@njit(nogil=True, cache=True)
def new_pool(n_samples, block_periods, k, record_periods):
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
        counters(),
        counters(),
        counters(),
        counters(),
        counters(),
        counters(),
        np.zeros(LANES),
        np.zeros(LANES),
        np.zeros((LANES, n_samples + 1, 3)),
        np.zeros((LANES, block_periods + 1, N_STROBE_COMPONENTS)),
        np.zeros((LANES, k)),
        np.zeros((LANES, record_periods, k)),
        counters(),
        np.ones(LANES),
    )


def run_chunk_batched(points, config, lines, starts, out, stop):
    """``reduce.run_chunk`` with LANES lines advanced in lockstep, bitwise the same
    (:func:`run_pool`, compiled for the step with tangent lanes or the one without).

    A plain function, so that a sweep compiles only the version of the step it runs: the
    choice is a type (True or None), not a value read inside one compiled function, which
    compiled both. Each version of ``block._rest_of_step`` costs some 45 s of Numba's
    front end on a 2-core machine (its eight-lane inlining), so the first run's compile
    fell from 149 s to 93 s (issue 20).
    """
    tangent_mode = True if config.lyapunov_count > 0 else None
    return run_pool(points, config, lines, starts, out, stop, tangent_mode)


# error_model="numpy": idle lanes (no point left for them) hold zeros and divide by a zero
# Δt; IEEE inf/NaN there is harmless and ignored, and no per-division check is compiled in.
@njit(nogil=True, cache=True, error_model="numpy")
def run_pool(points, config, lines, starts, out, stop, tangent_mode):
    """The batched kernel (:func:`run_chunk_batched`): ``tangent_mode`` True where the
    points carry tangent lanes, None where none do (``block.step``'s two versions).

    A pool of LANES lanes: each takes the next line (longest first) and runs its points in
    order; when a point's window ends the lane is reduced (``window.finish_point``) and
    refilled, so lanes never wait for each other; only the last lines of a chunk leave lanes
    idle. With ``config.lyapunov_count`` = k, a point takes a group of 1 + k lanes (≤ LANES):
    its own and one per tangent vector (``kernels.tangent``), renormalised at its period
    boundaries. Arguments as ``reduce.run_chunk``. ``stop`` is a ``kernels.cancel`` flag,
    read between blocks of steps: returns 1 if it stopped the chunk part-way (the outputs
    are then incomplete), 0 when every point is done.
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
    lengths = total_steps(
        points, config.dt, S, M, config.max_resolution, periods, config.step_divisor
    )
    n_lines = lines.first.shape[0] - 1
    line_lengths = np.zeros(n_lines, dtype=np.int64)
    for j in range(n_lines):
        for at in range(lines.first[j], lines.first[j + 1]):
            line_lengths[j] += lengths[lines.order[at]]
    line_order = np.argsort(-line_lengths, kind="mergesort")
    n_tangents = config.lyapunov_count
    G = 1 + n_tangents  # lanes a point takes
    tangents = n_tangents > 0
    R = config.record_periods
    pool = new_pool(R * S, config.transient_periods, n_tangents, R)
    scratch = (np.empty((n_tangents, 3, M)), np.empty((n_tangents, 4)), np.empty(n_tangents))
    events = lane_events(M)  # the fix-up pass's flat scratch (block_events.LaneEvents)
    split_counters = np.ones(1, dtype=np.int64)  # redo_events: Tangents counters it ignores
    next_line = np.int64(0)  # not a literal 0, which compiled _fill_lane twice (6 s)
    f_lo = M - 2 if config.forcing == FORCING_CONSISTENT else 0
    u_tip, v_tip = (N_HEADER + NODE.u) * L, (N_HEADER + NODE.v) * L
    while True:
        if cancel.raised(stop):
            return 1
        # per-lane bookkeeping after the last step: samples, the end of a transient block
        # or of the window; a lane that is done (or has never run) is reduced and takes the
        # next point of its line, or the next line
        busy = 0
        for group in range(L // G):
            l = group * G
            n = pool.n[l]
            done = False
            if pool.point[l] < 0:
                pass
            elif lane(B, ROW.bad, l) != 0.0:
                pool.code[l] = status.NONFINITE
                done = True
            else:
                if n > pool.start[l]:
                    pool.countdown[l] -= 1
                    if pool.countdown[l] == 0:
                        pool.countdown[l] = pool.every[l]
                        j = pool.written[l]
                        if pool.window[l]:
                            pool.samples[l, j, 0] = B[u_tip + l]
                            pool.samples[l, j, 1] = B[v_tip + l]
                            pool.samples[l, j, 2] = lane(B, ROW.x, l)
                        else:
                            _strobe_row(B, l, pool, j)
                        pool.written[l] = j + 1
                        if tangents and (not pool.window[l] or j % S == 0):  # a period ends
                            _renormalise(B, l, M, pool, scratch)
                if n == pool.end[l]:
                    if _too_deep(B, l):
                        pool.code[l] = status.DEEP_PENETRATION  # this segment's verdict
                    if pool.window[l]:
                        done = True
                    else:
                        _end_block(B, l, pool, points[pool.point[l]], config)
            if done:
                _finish_lane(B, l, points, config, pool, out)
            if pool.point[l] >= 0 and not done:
                busy += 1
                continue
            if done or next_line < n_lines:
                next_line, started = _fill_lane(
                    B, l, points, lines, line_order, next_line, config, starts, pool, out
                )
                busy += started
                if started and tangents:
                    _fill_tangents(B, l, n_tangents, M, pool, points[pool.point[l]])
        if busy == 0:
            return 0

        # steps every lane can take before it next needs the bookkeeping above: to its next
        # sample (every segment ends on one) or its next resync
        k = hht.PHASE_RESYNC
        for group in range(L // G):
            l = group * G
            if pool.point[l] >= 0:
                k = min(k, pool.countdown[l], hht.PHASE_RESYNC - pool.n[l] % hht.PHASE_RESYNC)
        for group in range(L // G):
            l = group * G
            if pool.point[l] >= 0:
                pool.countdown[l] -= k - 1  # the bookkeeping takes the last one
        # after a step in which some lane's contact began or ended, the fix-up pass redoes
        # its lanes as the single-run kernel's split step (numerics §11, block_events.redo_events)
        for _ in range(k - 1):
            step(B, M, staggered, f_lo, tangent_mode)
            if event_step(B):
                redo_events(B, M, events, split_counters)
        last_step(B, M, staggered, f_lo, pool.n, k, tangent_mode)
        if event_step(B):
            redo_events(B, M, events, split_counters)
        for l in range(L):
            pool.n[l] += k


@njit(nogil=True, cache=True)
def _finish_lane(B, l, points, config, pool, out):
    """Reduce lane ``l``'s point (window.finish_point) and keep its final state."""
    L = LANES
    p = pool.point[l]
    steady = pool.steady[l]
    ends = Window(
        pool.dt[l], pool.code[l], pool.x_start[l], lane(B, ROW.x, l), pool.used[l], steady
    )
    finish_point(p, points[p], config, ends, lane_stats(B, l), pool.samples[l], out)
    if pool.code[l] in (status.NONFINITE, status.STAGGERED_UNSTABLE):
        return
    written = pool.lyapunov_written[l]
    history, steps, dt = pool.lyapunov_history[l], pool.steps[l], pool.dt[l]
    lyapunov_exponents(out, p, history, written, steps, dt, out.periods[p])
    for i in range(config.M):
        o = (N_HEADER + i * NV) * L + l
        out.final_beam[p, 0, i] = B[o + NODE.u * L]
        out.final_beam[p, 1, i] = B[o + NODE.v * L]
        out.final_beam[p, 2, i] = B[o + NODE.a * L]
    out.final_slider[p, 0] = lane(B, ROW.x, l)
    out.final_slider[p, 1] = lane(B, ROW.xd, l)
    out.final_slider[p, 2] = lane(B, ROW.xa, l)
    out.final_slider[p, 3] = lane(B, ROW.fc, l)


@njit(nogil=True, cache=True)
def _clear_group(B, l, G, M):
    """Zero lanes l … l+G−1, as lanes that never ran: an idle lane still steps with the
    others, and the state it had left would decay into subnormal floats (a tangent lane
    no longer renormalised, a free beam's modes), whose arithmetic takes microcode assists
    on x86: one idle chunk tail ran 60 × slower. Zeros and the NaN of Δt = 0 cost nothing."""
    L = LANES
    for row in range(N_HEADER + NV * M):
        for t in range(l, l + G):
            B[row * L + t] = 0.0


@njit(nogil=True, cache=True)
def _fill_lane(B, l, points, lines, line_order, next_line, config, starts, pool, out):
    """Load lane ``l``'s next point: the next of its line, which carries the state the lane
    holds (numerics §10, as ``constants.restart``), or the first of the next line, from its
    own initial state (``constants.prepare``) or a given one (``starts``).

    Points the staggered scheme refuses are reduced at once and skipped (the line's next
    point then starts from its own initial state, as after any fatal status). Returns
    (next_line, 1 if the lane now runs a point else 0).
    """
    L = LANES
    M, S = config.M, config.samples_per_period
    carry = pool.point[l] >= 0 and pool.code[l] not in (
        status.NONFINITE,
        status.STAGGERED_UNSTABLE,
    )
    at = pool.at[l] + 1
    if pool.point[l] < 0 or at >= pool.line_end[l]:
        carry = False
        at = pool.line_end[l]  # none: take a new line
    while True:
        if at >= pool.line_end[l]:
            if next_line >= line_order.shape[0]:
                pool.point[l] = -1
                _clear_group(B, l, 1 + config.lyapunov_count, M)
                return next_line, 0
            j = line_order[next_line]
            next_line += 1
            at, pool.line_end[l] = lines.first[j], lines.first[j + 1]
            carry = False
            if at >= pool.line_end[l]:
                continue
        p = lines.order[at]
        point = points[p]
        dtp, steps = point_steps(point, config.dt, S, M, config.max_resolution, config.step_divisor)
        pool.at[l] = at
        if config.scheme == SCHEME_STAGGERED and hht.staggered_refused(
            dtp, point[PARAM.m], point[PARAM.kappa]
        ):
            # as single_run.advance: refused, nothing run
            ends = Window(dtp, status.STAGGERED_UNSTABLE, 0.0, 0.0, 0, 0)
            finish_point(p, point, config, ends, new_stats(), pool.samples[l], out)
            carry = False
            at += 1
            continue
        break
    numerics = Numerics(M, dtp, config.alpha, config.scheme, config.forcing)
    k, factors, state = prepare(point_model(point), numerics)
    given = -1 if carry else starts.index[p]
    for c in range(len(k)):
        set_lane(B, FIRST_CONSTANT + c, l, k[c])
    for i in range(M):
        o = (N_HEADER + i * NV) * L + l
        if given >= 0:
            beam = starts.beam[given]
            B[o + NODE.u * L], B[o + NODE.v * L] = beam[0, i], beam[1, i]
            B[o + NODE.a * L] = beam[2, i]
        elif not carry:
            B[o + NODE.u * L], B[o + NODE.v * L] = state.u[i], state.v[i]
            B[o + NODE.a * L] = state.a[i]
        B[o + NODE.w * L] = factors.w[i]
        for c in range(5):
            B[o + (NODE.f0 + c) * L] = factors.ul[c, i]
        B[o + NODE.fa * L], B[o + NODE.fb * L] = factors.fa[i], factors.fb[i]
    if given >= 0:
        sl = starts.slider[given]
        set_lane(B, ROW.x, l, sl[0])
        set_lane(B, ROW.xd, l, sl[1])
        set_lane(B, ROW.xa, l, sl[2])
        set_lane(B, ROW.fc, l, sl[3])
    elif not carry:
        set_lane(B, ROW.x, l, state.x)
        set_lane(B, ROW.xd, l, state.xd)
        set_lane(B, ROW.xa, l, state.xa)
        set_lane(B, ROW.fc, l, state.fc)
    if carry or given >= 0:
        xprev = carried_xprev(lane(B, ROW.x, l), lane(B, ROW.xd, l), dtp)
    else:
        xprev = state.xprev
    set_lane(B, ROW.xprev, l, xprev)
    set_lane(B, ROW.cos, l, state.cos)
    set_lane(B, ROW.sin, l, state.sin)
    set_lane(B, ROW.g_old, l, state.g_old)
    set_lane(B, ROW.p2_old, l, state.p2_old)
    set_lane(B, ROW.bad, l, 0.0)
    set_lane(B, ROW.follow, l, float(l))
    set_lane(B, ROW.tangent, l, 0.0)
    pool.point[l] = p
    pool.n[l] = 0
    pool.steps[l] = steps
    pool.used[l] = 0
    pool.steady[l] = 0
    pool.code[l] = status.OK
    pool.dt[l] = dtp
    if config.transient_periods > 0 and config.max_transient_periods > 0:
        _start_block(B, l, pool, min(config.transient_periods, config.max_transient_periods))
    else:
        _start_window(B, l, pool, config)
    return next_line, 1


@njit(nogil=True, cache=True)
def _fill_tangents(B, l, n_tangents, M, pool, point):
    """Lanes l+1 … l+k: the tangent vectors of lane l's point, started as kernels.tangent
    starts them: its constants with the drive removed (E = 0, old drive terms 0), its
    factors, and as state the starting vectors."""
    L = LANES
    start = new_tangents(n_tangents, M, pool.steps[l], 0, point[PARAM.a2])
    pool.lyapunov_sums[l, :] = 0.0
    pool.lyapunov_written[l] = 0
    pool.v_scale[l] = start.v_scale
    for j in range(n_tangents):
        t = l + 1 + j
        for row in range(FIRST_CONSTANT, FIRST_CONSTANT + N_CONSTANTS):
            set_lane(B, row, t, lane(B, row, l))
        set_lane(B, ROW.E, t, 0.0)
        for i in range(M):
            o = (N_HEADER + i * NV) * L
            for c in (NODE.w, NODE.f0, NODE.f1, NODE.f2, NODE.f3, NODE.f4, NODE.fa, NODE.fb):
                B[o + c * L + t] = B[o + c * L + l]
        for row in (ROW.xprev, ROW.g_old, ROW.p2_old, ROW.bad):
            set_lane(B, row, t, 0.0)
        set_lane(B, ROW.cos, t, lane(B, ROW.cos, l))
        set_lane(B, ROW.sin, t, lane(B, ROW.sin, l))
        set_lane(B, ROW.follow, t, float(l))
        set_lane(B, ROW.tangent, t, 1.0)
        set_lane_stats(B, t, new_stats())
        pool.n[t] = 0
    _put_tangents(B, l, M, start.beam, start.slider)


@njit(nogil=True, cache=True)
def _get_tangents(B, l, M, beam, slider):
    """Lane l's tangent vectors, from its lanes l+1 … l+k into ``beam`` (k, 3, M) and
    ``slider`` (k, 4) (containers.Tangents' layout)."""
    L = LANES
    for j in range(beam.shape[0]):
        t = l + 1 + j
        for i in range(M):
            o = (N_HEADER + i * NV) * L + t
            beam[j, 0, i] = B[o + NODE.u * L]
            beam[j, 1, i] = B[o + NODE.v * L]
            beam[j, 2, i] = B[o + NODE.a * L]
        for c, row in enumerate((ROW.x, ROW.xd, ROW.xa, ROW.fc)):
            slider[j, c] = lane(B, row, t)


@njit(nogil=True, cache=True)
def _put_tangents(B, l, M, beam, slider):
    """:func:`_get_tangents` the other way: the vectors into lanes l+1 … l+k."""
    L = LANES
    for j in range(beam.shape[0]):
        t = l + 1 + j
        for i in range(M):
            o = (N_HEADER + i * NV) * L + t
            B[o + NODE.u * L] = beam[j, 0, i]
            B[o + NODE.v * L] = beam[j, 1, i]
            B[o + NODE.a * L] = beam[j, 2, i]
        for c, row in enumerate((ROW.x, ROW.xd, ROW.xa, ROW.fc)):
            set_lane(B, row, t, slider[j, c])


@njit(nogil=True, cache=True)
def _renormalise(B, l, M, pool, scratch):
    """Lane l's tangent vectors (lanes l+1 … l+k) through kernels.tangent.renormalise, as
    the single-run kernel renormalises its own; counted in the window only."""
    beam, slider, norms = scratch
    _get_tangents(B, l, M, beam, slider)
    flag = np.full(1, pool.window[l], dtype=np.int64)
    t_all = Tangents(
        beam, slider, 1, np.ones(1, dtype=np.int64), pool.lyapunov_sums[l], flag,
        pool.lyapunov_history[l], pool.lyapunov_written[l : l + 1], pool.v_scale[l],
    )  # fmt: skip
    renormalise(t_all, norms)
    _put_tangents(B, l, M, beam, slider)


@njit(nogil=True, cache=True)
def _too_deep(B, l):
    return too_deep(lane_stats(B, l), lane(B, ROW.kappa, l), lane(B, ROW.g1, l), lane(B, ROW.g2, l))


@njit(nogil=True, cache=True)
def _strobe_row(B, l, pool, j):
    """Row j of lane ``l``'s transient block: tip, tip velocity, gap (window.settled)."""
    L = LANES
    tip = B[(N_HEADER + NODE.u) * L + l]
    pool.strobe[l, j, 0] = tip
    pool.strobe[l, j, 1] = B[(N_HEADER + NODE.v) * L + l]
    pool.strobe[l, j, 2] = tip - lane(B, ROW.x, l)


@njit(nogil=True, cache=True)
def _start_block(B, l, pool, periods):
    """A transient block of ``periods`` drive periods for lane ``l``, from its step now."""
    n = pool.n[l]
    pool.window[l] = 0
    pool.start[l] = n
    pool.end[l] = n + periods * pool.steps[l]
    pool.every[l] = pool.steps[l]
    pool.countdown[l] = pool.every[l]
    _strobe_row(B, l, pool, 0)
    pool.written[l] = 1
    set_lane_stats(B, l, new_stats())


@njit(nogil=True, cache=True)
def _end_block(B, l, pool, point, config):
    """After a transient block: the window if the block repeated (window.settled) or the
    transient has reached max_transient_periods, else another block."""
    nb = pool.written[l] - 1
    pool.used[l] += nb
    stats = lane_stats(B, l)
    omega = point[PARAM.omega]
    tip_range = stats.tip_max - stats.tip_min
    if settled(pool.strobe[l], nb + 1, omega, tip_range, config.period_max, config.steady_tol):
        pool.steady[l] = 1
    left = config.max_transient_periods - pool.used[l]
    if pool.steady[l] or left <= 0:
        _start_window(B, l, pool, config)
    else:
        _start_block(B, l, pool, min(config.transient_periods, left))


@njit(nogil=True, cache=True)
def _start_window(B, l, pool, config):
    """The recorded window for lane ``l``: its first sample and fresh statistics."""
    L = LANES
    n = pool.n[l]
    pool.window[l] = 1
    pool.start[l] = n
    pool.end[l] = n + config.record_periods * pool.steps[l]
    pool.every[l] = pool.steps[l] // config.samples_per_period
    pool.countdown[l] = pool.every[l]
    pool.samples[l, 0, 0] = B[(N_HEADER + NODE.u) * L + l]
    pool.samples[l, 0, 1] = B[(N_HEADER + NODE.v) * L + l]
    pool.samples[l, 0, 2] = lane(B, ROW.x, l)
    pool.written[l] = 1
    pool.x_start[l] = lane(B, ROW.x, l)
    set_lane_stats(B, l, new_stats())
