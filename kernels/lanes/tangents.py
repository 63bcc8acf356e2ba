"""A lane's tangent vectors in the lane pool (``kernels.lanes.pool``): point l's k tangent vectors
ride in lanes l+1 … l+k of the block, through the step's own derivative there
(``block.step``'s tangent lanes); these start them as ``kernels.step.tangent`` starts a single
run's, move them between the lanes and the (k, 3, M) / (k, 4) arrays of
``containers.Tangents``, and renormalise them as the single-run kernel does."""

import numpy as np

from kernels.containers import PARAM, Constants, Tangents
from kernels.jit import njit
from kernels.lanes.layout import (
    FIRST_CONSTANT,
    LANES,
    N_HEADER,
    NODE,
    NV,
    ROW,
    lane,
    set_lane,
    set_lane_stats,
)
from kernels.step import new_stats, new_tangents, no_powers, renormalise

N_CONSTANTS = len(Constants._fields)


@njit(nogil=True, cache=True)
def fill_tangents(B, l, n_tangents, M, pool, point):
    """Lanes l+1 … l+k: the tangent vectors of lane l's point, started as kernels.step.tangent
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
    put_tangents(B, l, M, start.beam, start.slider)


@njit(nogil=True, cache=True)
def get_tangents(B, l, M, beam, slider):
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
def put_tangents(B, l, M, beam, slider):
    """:func:`get_tangents` the other way: the vectors into lanes l+1 … l+k."""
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
def renormalise_lane(B, l, M, pool, scratch):
    """Lane l's tangent vectors (lanes l+1 … l+k) through kernels.step.tangent.renormalise, as
    the single-run kernel renormalises its own; counted in the window only."""
    beam, slider, norms = scratch
    get_tangents(B, l, M, beam, slider)
    flag = np.full(1, pool.window[l], dtype=np.int64)
    t_all = Tangents(
        beam, slider, 1, np.ones(1, dtype=np.int64), pool.lyapunov_sums[l], flag,
        pool.lyapunov_history[l], pool.lyapunov_written[l : l + 1], pool.v_scale[l],
        no_powers(), np.zeros(2, dtype=np.int64),
    )  # fmt: skip
    renormalise(t_all, norms)
    put_tangents(B, l, M, beam, slider)
