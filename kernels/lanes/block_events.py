"""The eight-lane block's fix-up pass for contact events (numerics §11): a step whose gap
crossed a stop in some lanes is redone, lane by lane, from the start states the step left
in those lanes' rows (``events.kept``), by ``kernels.step.split.split_step``, the single-run
kernel's
own split step, so that the two kernels stay bitwise equal; its flat scratch array
(:class:`LaneEvents`) is allocated once per pool."""

from typing import NamedTuple

import numpy as np

from kernels.containers import Factors, Tangents
from kernels.jit import njit
from kernels.lanes.contacts import _any, _row
from kernels.lanes.layout import (
    LANES,
    N_HEADER,
    NODE,
    NV,
    ROW,
    lane,
    lane_constants,
    lane_stats,
    set_lane,
    set_lane_stats,
)
from kernels.step import banded, events, hht, no_powers, split_step


class LaneEvents(NamedTuple):
    """Scratch of the fix-up pass that redoes the lanes whose step crosses a stop as the
    single-run kernel's split step (numerics §11, :func:`redo_events`): views into one flat
    array (:func:`lane_events`, :func:`event_views`), used by the pass only, which runs
    after the step (``pool.run_chunk_batched``). The step itself never sees it: a tuple of
    some thirty arrays passed to every step halved the batched kernel's speed, and a store
    to a second array in the step, even on a branch seldom taken, cost a third (LLVM must
    then assume it aliases the block, ``kernels.lanes.layout``); what the pass needs of a step
    (drive phase, old drive terms, free-flight gap) goes into the block's own rows, and the
    crossing lanes keep their start states in theirs (``events.kept``): a copy of every
    lane's state on an event step, its code inside the step, cost 7 % on every step."""

    u: np.ndarray  # (M,) one lane's beam, for split.split_step
    v: np.ndarray
    a: np.ndarray
    fa: np.ndarray  # (M,) its forcing shapes
    fb: np.ndarray
    beam: np.ndarray  # (LANES − 1, 3, M), (LANES − 1, 4): its tangent vectors
    slider: np.ndarray
    split: events.SplitWork
    sums: np.ndarray  # (LANES,) and the history: Tangents fields the split step ignores
    history: np.ndarray


@njit(nogil=True, cache=True)
def lane_events(M):
    """The fix-up pass's scratch for an M-node beam: one flat array (:class:`LaneEvents`)."""
    n = 5 * M + (LANES - 1) * (3 * M + 4) + 31 * M + (3 * M + 4) + LANES
    E = np.zeros(n)
    banded.fill_h_band(event_views(E, M).split.H)  # set once: the split step only reads it
    return E


@njit(nogil=True, cache=True)
def event_views(E, M):
    """:class:`LaneEvents`: the parts of the flat array ``E`` (:func:`lane_events`)."""
    L = LANES
    o = 0
    u, v, a, fa, fb = (
        E[o : o + M],
        E[o + M : o + 2 * M],
        E[o + 2 * M : o + 3 * M],
        E[o + 3 * M : o + 4 * M],
        E[o + 4 * M : o + 5 * M],
    )
    o += 5 * M
    beam = E[o : o + (L - 1) * 3 * M].reshape((L - 1, 3, M))
    o += (L - 1) * 3 * M
    slider = E[o : o + (L - 1) * 4].reshape((L - 1, 4))
    o += (L - 1) * 4
    band = 5 * M
    s = o  # the split step's three band matrices, its sixteen vectors and its δθ
    q = s + 3 * band

    def vector(j):
        return E[q + j * M : q + (j + 1) * M]

    def matrix(j):
        return E[s + j * band : s + (j + 1) * band].reshape((5, M))

    split = events.SplitWork(
        matrix(0), vector(0), matrix(1), matrix(2), vector(1), vector(2), vector(3), vector(4),
        vector(5), vector(6), vector(7), vector(8), vector(9), vector(10), vector(11),
        vector(12), vector(13), vector(14), vector(15), E[q + 16 * M : q + 19 * M + 4],
    )  # fmt: skip
    end = q + 19 * M + 4
    return LaneEvents(
        u, v, a, fa, fb, beam, slider, split, E[end : end + L], E[:0].reshape((0, L)),
    )  # fmt: skip


@njit(inline="always")
def event_step(B):
    """True after a step in which some lane's contact began or ended (row ``candidate``):
    the pool then calls :func:`redo_events`."""
    return _any(_row(B, ROW.candidate))


@njit(nogil=True, cache=True)
def redo_events(B, M, E, counters):
    """The fix-up pass, after the step: each lane whose gap crossed a stop this step (row
    ``candidate``, ``events.event_candidate``), in lane order, redone from its start state
    by ``split.split_step`` — the single-run kernel's own split step, so both stay bitwise
    equal — with its tangent lanes. The step left those lanes' state rows as they were at
    its start (``events.kept``) and wrote their free-flight gap and the drive terms of the
    step into rows of the block; ``E`` is the pass's scratch, ``counters`` an int64 array
    of one (no allocation per event)."""
    L = LANES
    work = event_views(E, M)
    for l in range(L):
        if lane(B, ROW.candidate, l) == 0.0 or lane(B, ROW.tangent, l) != 0.0:
            continue
        k = lane_constants(B, l)
        x, xd = lane(B, ROW.x, l), lane(B, ROW.xd, l)
        xa, fc = lane(B, ROW.xa, l), lane(B, ROW.fc, l)
        p = lane(B, ROW.p, l)
        for i in range(M):
            o = (N_HEADER + i * NV) * L + l
            work.u[i] = B[o + NODE.u * L]
            work.v[i] = B[o + NODE.v * L]
            work.a[i] = B[o + NODE.a * L]
            work.fa[i] = B[o + NODE.fa * L]
            work.fb[i] = B[o + NODE.fb * L]
        # the stop it crosses: event_candidate's test, on the same start state
        level = events.crossed_stop(work.u[0] - x, p, fc, lane(B, ROW.fc_new, l), k.g1, k.g2)
        n_t = 0
        for t in range(L):  # its tangent lanes, in order (lane_tangents.fill_tangents)
            if lane(B, ROW.tangent, t) != 0.0 and int(lane(B, ROW.follow, t)) == l:
                _tangent_of_lane(B, M, t, work.beam[n_t], work.slider[n_t])
                n_t += 1
        c = counters  # Tangents' counters, which the split step does not read
        tangents = Tangents(
            work.beam[:n_t], work.slider[:n_t], 1, c, work.sums, c, work.history, c, 1.0,
            no_powers(), c,
        )  # fmt: skip
        factors = Factors(work.split.ul, work.split.w, work.fa, work.fb)
        phase = (
            lane(B, ROW.cos0, l), lane(B, ROW.sin0, l), lane(B, ROW.cos, l),
            lane(B, ROW.sin, l), lane(B, ROW.g_prev, l), lane(B, ROW.p2_prev, l),
        )  # fmt: skip
        start = lane_stats(B, l)
        # no energy terms, typed as the single-run loop's runtime bool: a literal False
        # compiles a split_step of its own, which the orbit's kernel cannot load from the
        # cache; this one it loads instead of compiling it again
        energy = n_t < 0
        x, xd, xa, fc_new, _, _, _, tip_v, x_v, _, _ = split_step(
            k, factors, work.u, work.v, work.a, x, xd, xa, fc, level, p, phase, tangents,
            work.split, energy,
        )  # fmt: skip
        for i in range(M):
            o = (N_HEADER + i * NV) * L + l
            B[o + NODE.u * L] = work.u[i]
            B[o + NODE.v * L] = work.v[i]
            B[o + NODE.a * L] = work.a[i]
        set_lane(B, ROW.x, l, x)
        set_lane(B, ROW.xd, l, xd)
        set_lane(B, ROW.xa, l, xa)
        set_lane(B, ROW.fc_new, l, fc_new)
        set_lane(B, ROW.fc, l, fc_new)
        # its statistics, which the step left as they were at its start, with this step
        stuck = hht.stuck_step(k.F_r, xd, xa)
        set_lane_stats(B, l, hht.add_step(start, work.u[0], x, fc_new, fc, tip_v, x_v, stuck))
        n_t = 0
        for t in range(L):
            if lane(B, ROW.tangent, t) != 0.0 and int(lane(B, ROW.follow, t)) == l:
                _put_tangent_lane(B, M, t, work.beam[n_t], work.slider[n_t])
                n_t += 1


@njit(inline="always")
def _tangent_of_lane(B, M, t, beam, slider):
    """Lane t's state, which the step kept, as a tangent vector: beam (3, M), slider (4)."""
    L = LANES
    for i in range(M):
        o = (N_HEADER + i * NV) * L + t
        beam[0, i] = B[o + NODE.u * L]
        beam[1, i] = B[o + NODE.v * L]
        beam[2, i] = B[o + NODE.a * L]
    slider[0] = lane(B, ROW.x, t)
    slider[1] = lane(B, ROW.xd, t)
    slider[2] = lane(B, ROW.xa, t)
    slider[3] = lane(B, ROW.fc, t)


@njit(inline="always")
def _put_tangent_lane(B, M, t, beam, slider):
    """A tangent vector into lane t: its nodes' u, v, a, its x, ẋ, ẍ and new fc."""
    L = LANES
    for i in range(M):
        o = (N_HEADER + i * NV) * L + t
        B[o + NODE.u * L] = beam[0, i]
        B[o + NODE.v * L] = beam[1, i]
        B[o + NODE.a * L] = beam[2, i]
    set_lane(B, ROW.x, t, slider[0])
    set_lane(B, ROW.xd, t, slider[1])
    set_lane(B, ROW.xa, t, slider[2])
    set_lane(B, ROW.fc_new, t, slider[3])
    set_lane(B, ROW.fc, t, slider[3])
