"""A chunk of sweep points run through ``kernels.lanes.block`` eight at a time, as a lane pool.

``run_chunk_batched`` is ``chunk.run_chunk`` with the lines of points advanced LANES at a
time by :func:`kernels.lanes.block.step`, bitwise the same (``tests/test_batch.py``). Each lane has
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

from kernels import cancel, status
from kernels.containers import FORCING_CONSISTENT, PARAM, SCHEME_STAGGERED
from kernels.jit import njit
from kernels.lanes.block import last_step, step
from kernels.lanes.block_events import event_step, lane_events, redo_events
from kernels.lanes.layout import LANES, N_HEADER, NODE, ROW, buffer_size, lane
from kernels.lanes.schedule import end_block, fill_lane, finish_lane, lane_too_deep, strobe_row
from kernels.lanes.tangents import fill_tangents, renormalise_lane
from kernels.point import N_STROBE_COMPONENTS, total_steps
from kernels.step import hht

# the rail's terms (numerics §14): a chunk without any runs block.step's version without them
RAIL_PARAMS = [PARAM.F_r, PARAM.c_r, PARAM.k_r, PARAM.c_s]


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
    v_scale: np.ndarray  # its tangent norm's velocity weight (kernels.step.tangent)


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
    """``chunk.run_chunk`` with LANES lines advanced in lockstep, bitwise the same
    (:func:`run_pool`, compiled for the step with tangent lanes or the one without, and
    with the rail's terms or without).

    A plain function, so that a sweep compiles only the version of the step it runs: the
    choice is a type (True or None), not a value read inside one compiled function, which
    compiled both. Each version of ``block._rest_of_step`` is a long compile in Numba's
    front end (its eight-lane inlining), so the first run compiles only the versions its
    chunk uses.
    """
    tangent_mode = True if config.lyapunov_count > 0 else None
    rail_mode = True if np.any(points[:, RAIL_PARAMS] != 0.0) else None
    return run_pool(points, config, lines, starts, out, stop, tangent_mode, rail_mode)


# error_model="numpy": idle lanes (no point left for them) hold zeros and divide by a zero
# Δt; IEEE inf/NaN there is harmless and ignored, and no per-division check is compiled in.
@njit(nogil=True, cache=True, error_model="numpy")
def run_pool(points, config, lines, starts, out, stop, tangent_mode, rail_mode):
    """The batched kernel (:func:`run_chunk_batched`): ``tangent_mode`` True where the
    points carry tangent lanes, None where none do; ``rail_mode`` True where some point has
    a rail term, None where none has (``block.step``'s versions).

    A pool of LANES lanes: each takes the next line (longest first) and runs its points in
    order; when a point's window ends the lane is reduced (``summaries.finish_point``) and
    refilled, so lanes never wait for each other; only the last lines of a chunk leave lanes
    idle. With ``config.lyapunov_count`` = k, a point takes a group of 1 + k lanes (≤ LANES):
    its own and one per tangent vector (``kernels.step.tangent``), renormalised at its period
    boundaries. Arguments as ``kernels.point.run_chunk``. ``stop`` is a ``kernels.cancel`` flag,
    read between blocks of steps: returns 1 if it stopped the chunk part-way (the outputs
    are then incomplete), 0 when every point is done.
    """
    # One of the two functions over 80 lines, on purpose: its per-lane bookkeeping
    # runs every few steps (a sample every steps_per_period / samples_per_period steps: 2 or 3
    # at the default grid's high ω), and moved into functions of its own, inline or not, it
    # costs a large share of the kernel's speed (scripts/batched_throughput.py measures it).
    L = LANES
    M, S = config.M, config.samples_per_period
    staggered = config.scheme == SCHEME_STAGGERED
    # 64-byte aligned: every lane group is then one cache line, and a store of row i is
    # forwarded whole to the load of it in row i+1 of the banded solve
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
    next_line = np.int64(0)  # not a literal 0, which would compile fill_lane twice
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
                            strobe_row(B, l, pool, j)
                        pool.written[l] = j + 1
                        if tangents and (not pool.window[l] or j % S == 0):  # a period ends
                            renormalise_lane(B, l, M, pool, scratch)
                if n == pool.end[l]:
                    if lane_too_deep(B, l):
                        pool.code[l] = status.DEEP_PENETRATION  # this segment's verdict
                    if pool.window[l]:
                        done = True
                    else:
                        end_block(B, l, pool, points[pool.point[l]], config)
            if done:
                finish_lane(B, l, points, config, pool, out)
            if pool.point[l] >= 0 and not done:
                busy += 1
                continue
            if done or next_line < n_lines:
                chunk = (points, lines, line_order, starts)  # built here, not held by the loop
                next_line, started = fill_lane(B, l, chunk, next_line, config, pool, out)
                busy += started
                if started and tangents:
                    fill_tangents(B, l, n_tangents, M, pool, points[pool.point[l]])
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
            step(B, M, staggered, f_lo, tangent_mode, rail_mode)
            if event_step(B):
                redo_events(B, M, events, split_counters)
        last_step(B, M, staggered, f_lo, pool.n, k, tangent_mode, rail_mode)
        if event_step(B):
            redo_events(B, M, events, split_counters)
        for l in range(L):
            pool.n[l] += k
