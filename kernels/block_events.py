"""The eight-lane block's fix-up pass for contact events (numerics §11): a step whose gap
crossed a stop in some lanes is redone, lane by lane, from the start states the step saved
(``kernels.block._save_lanes``), by ``kernels.split.split_step``, the single-run kernel's
own split step, so that the two kernels stay bitwise equal; its flat scratch array
(:class:`LaneEvents`) is allocated once per pool."""

from typing import NamedTuple

import numpy as np
from numba import njit

from kernels import banded, events, hht
from kernels.block import _any, _row
from kernels.containers import Factors, Tangents
from kernels.layout import (
    FIRST_STATS,
    LANES,
    N_HEADER,
    N_STATS,
    NODE,
    NV,
    ROW,
    lane,
    lane_constants,
    saved_offset,
    set_lane,
)
from kernels.split import split_step


class LaneEvents(NamedTuple):
    """Scratch of the fix-up pass that redoes the lanes whose step crosses a stop as the
    single-run kernel's split step (numerics §11, :func:`redo_events`): views into one flat
    array (:func:`lane_events`, :func:`event_views`), used by the pass only, which runs
    after the step (``batch.run_chunk_batched``). The step itself never sees it: a tuple of
    some thirty arrays passed to every step halved the batched kernel's speed, and a store
    to a second array in the step, even on a branch seldom taken, cost a third (LLVM must
    then assume it aliases the block, ``kernels.layout``); what the pass needs of a step
    (drive phase, old drive terms, start states) goes into the block's own rows."""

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
    n = 5 * M + (LANES - 1) * (3 * M + 4) + 25 * M + LANES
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
    s = o  # the split step's three band matrices, then its ten vectors
    q = s + 3 * band

    def vector(j):
        return E[q + j * M : q + (j + 1) * M]

    def matrix(j):
        return E[s + j * band : s + (j + 1) * band].reshape((5, M))

    split = events.SplitWork(
        matrix(0), vector(0), matrix(1), matrix(2), vector(1), vector(2), vector(3), vector(4),
        vector(5), vector(6), vector(7), vector(8), vector(9),
    )  # fmt: skip
    end = q + 10 * M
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
    """The fix-up pass, after the step: each lane whose gap crossed a stop this step (by
    ``events.crossed_stop`` from its saved start state), in lane order, redone from that
    state by ``split.split_step`` — the single-run kernel's own split step, so both stay
    bitwise equal — with its tangent lanes; the vector step's results for it replaced.
    The block's rows hold every lane's candidate flag, free-flight gap and drive terms of
    the step and their start states (:func:`_save_lanes`), ``E`` the pass's scratch,
    ``counters`` an int64 array of one (no allocation per event)."""
    L = LANES
    work = event_views(E, M)
    saved = B[saved_offset(M) :]

    base = 3 * M  # the saved header rows' first index
    for l in range(L):
        if lane(B, ROW.candidate, l) == 0.0:
            continue
        k = lane_constants(B, l)
        x = saved[base * L + l]
        fc = saved[(base + 3) * L + l]
        u0 = saved[l]
        p = lane(B, ROW.p, l)
        level = events.crossed_stop(u0 - x, p, fc, lane(B, ROW.fc_new, l), k.g1, k.g2)
        if level != level:
            continue  # no crossing: the vector step's result is the single-run one
        for i in range(M):
            o = (N_HEADER + i * NV) * L + l
            work.u[i] = saved[(3 * i) * L + l]
            work.v[i] = saved[(3 * i + 1) * L + l]
            work.a[i] = saved[(3 * i + 2) * L + l]
            work.fa[i] = B[o + NODE.fa * L]
            work.fb[i] = B[o + NODE.fb * L]
        n_t = 0
        for t in range(L):  # its tangent lanes, in order (lane_tangents.fill_tangents)
            if lane(B, ROW.tangent, t) != 0.0 and int(lane(B, ROW.follow, t)) == l:
                _saved_tangent(saved, M, t, work.beam[n_t], work.slider[n_t])
                n_t += 1
        c = counters  # Tangents' counters, which the split step does not read
        tangents = Tangents(
            work.beam[:n_t], work.slider[:n_t], 1, c, work.sums, c, work.history, c, 1.0
        )
        factors = Factors(work.split.ul, work.split.w, work.fa, work.fb)
        phase = (
            lane(B, ROW.cos0, l), lane(B, ROW.sin0, l), lane(B, ROW.cos, l),
            lane(B, ROW.sin, l), lane(B, ROW.g_prev, l), lane(B, ROW.p2_prev, l),
        )  # fmt: skip
        xd = saved[(base + 1) * L + l]
        xa = saved[(base + 2) * L + l]
        x, xd, xa, fc_new, _, _, _, tip_v, x_v, _, _ = split_step(
            k, factors, work.u, work.v, work.a, x, xd, xa, fc, level, p, phase, tangents,
            work.split, False,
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
        # its statistics again from the step's start, with the split step's results and
        # approach velocities (the vector step had added its own)
        s = base + 4  # the saved stats rows
        stats = hht.accumulate(
            saved[s * L + l], saved[(s + 1) * L + l], saved[(s + 2) * L + l],
            saved[(s + 3) * L + l], saved[(s + 4) * L + l], saved[(s + 5) * L + l],
            saved[(s + 6) * L + l], saved[(s + 7) * L + l], saved[(s + 8) * L + l],
            saved[(s + 9) * L + l], saved[(s + 10) * L + l], saved[(s + 11) * L + l],
            work.u[0], x, fc_new, fc, tip_v, x_v,
        )  # fmt: skip
        for j in range(N_STATS):
            set_lane(B, FIRST_STATS + j, l, stats[j])
        n_t = 0
        for t in range(L):
            if lane(B, ROW.tangent, t) != 0.0 and int(lane(B, ROW.follow, t)) == l:
                _put_tangent_lane(B, M, t, work.beam[n_t], work.slider[n_t])
                n_t += 1


@njit(inline="always")
def _saved_tangent(saved, M, t, beam, slider):
    """Lane t's saved start state as a tangent vector: beam (3, M), slider (4)."""
    L = LANES
    for i in range(M):
        for c in range(3):
            beam[c, i] = saved[(3 * i + c) * L + t]
    for c in range(4):
        slider[c] = saved[(3 * M + c) * L + t]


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
