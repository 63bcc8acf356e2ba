"""How a lane of the batched kernel's pool runs one point's schedule (``kernels.point``'s
``schedule``, numerics §10): fill a lane with its next point, start and end its transient
blocks, start its recorded window, finish it into the chunk's outputs."""

from kernels import status
from kernels.containers import PARAM, SCHEME_STAGGERED, Numerics, Window
from kernels.jit import njit
from kernels.lanes.layout import (
    FIRST_CONSTANT,
    LANES,
    N_HEADER,
    NODE,
    NV,
    ROW,
    lane,
    lane_stats,
    set_lane,
    set_lane_stats,
)
from kernels.point import (
    block_steady,
    carries,
    finish,
    finish_point,
    first_block,
    next_block,
    point_steps,
)
from kernels.step import carried_xprev, hht, new_stats, point_model, prepare, too_deep


@njit(nogil=True, cache=True)
def finish_lane(B, l, points, config, pool, out):
    """Lane ``l``'s point finished (:func:`finish`), and the final state it holds kept."""
    L = LANES
    p = pool.point[l]
    steady = pool.steady[l]
    ends = Window(
        pool.dt[l], pool.code[l], pool.x_start[l], lane(B, ROW.x, l), pool.used[l], steady
    )
    exponents = (pool.lyapunov_history[l], pool.lyapunov_written[l], pool.steps[l])
    if not finish(p, points[p], config, ends, lane_stats(B, l), pool.samples[l], exponents, out):
        return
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
def clear_group(B, l, G, M):
    """Zero lanes l … l+G−1, as lanes that never ran: an idle lane still steps with the
    others, and the state it had left would decay into subnormal floats (a tangent lane
    no longer renormalised, a free beam's modes), whose arithmetic takes microcode assists
    on x86: one idle chunk tail ran 60 × slower. Zeros and the NaN of Δt = 0 cost nothing."""
    L = LANES
    for row in range(N_HEADER + NV * M):
        for t in range(l, l + G):
            B[row * L + t] = 0.0


@njit(nogil=True, cache=True)
def fill_lane(B, l, chunk, next_line, config, pool, out):
    """Load lane ``l``'s next point: the next of its line, which carries the state the lane
    holds (numerics §10, as ``constants.restart``), or the first of the next line, from its
    own initial state (``constants.prepare``) or a given one (``starts``). ``chunk`` =
    (points, lines, line_order, starts): the chunk's parameter rows, its ``Lines``, the order
    the lines are taken in and its ``Starts``.

    Points the staggered scheme refuses are reduced at once and skipped (the line's next
    point then starts from its own initial state, as after any fatal status). Returns
    (next_line, 1 if the lane now runs a point else 0).
    """
    points, lines, line_order, starts = chunk
    M, S = config.M, config.samples_per_period
    carry = carries(pool.point[l], pool.code[l])
    at = pool.at[l] + 1
    if pool.point[l] < 0 or at >= pool.line_end[l]:
        carry = False
        at = pool.line_end[l]  # none: take a new line
    while True:
        if at >= pool.line_end[l]:
            if next_line >= line_order.shape[0]:
                pool.point[l] = -1
                clear_group(B, l, 1 + config.lyapunov_count, M)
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
    _load_lane(B, l, k, factors, state, carry, given, starts, dtp, M)
    pool.point[l] = p
    pool.n[l] = 0
    pool.steps[l] = steps
    pool.used[l] = 0
    pool.steady[l] = 0
    pool.code[l] = status.OK
    pool.dt[l] = dtp
    _next_segment(B, l, pool, config, first_block(config))
    return next_line, 1


@njit(nogil=True, cache=True)
def _load_lane(B, l, k, factors, state, carry, given, starts, dtp, M):
    """Lane ``l``'s constants and factors, and its state: carried (left as the lane holds
    it), the given start ``given`` of ``starts``, or the point's own initial ``state``."""
    L = LANES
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


@njit(nogil=True, cache=True)
def lane_too_deep(B, l):
    return too_deep(lane_stats(B, l), lane(B, ROW.kappa, l), lane(B, ROW.g1, l), lane(B, ROW.g2, l))


@njit(nogil=True, cache=True)
def strobe_row(B, l, pool, j):
    """Row j of lane ``l``'s transient block: tip, tip velocity, gap (window.settled)."""
    L = LANES
    tip = B[(N_HEADER + NODE.u) * L + l]
    pool.strobe[l, j, 0] = tip
    pool.strobe[l, j, 1] = B[(N_HEADER + NODE.v) * L + l]
    pool.strobe[l, j, 2] = tip - lane(B, ROW.x, l)


@njit(nogil=True, cache=True)
def start_block(B, l, pool, periods):
    """A transient block of ``periods`` drive periods for lane ``l``, from its step now."""
    n = pool.n[l]
    pool.window[l] = 0
    pool.start[l] = n
    pool.end[l] = n + periods * pool.steps[l]
    pool.every[l] = pool.steps[l]
    pool.countdown[l] = pool.every[l]
    strobe_row(B, l, pool, 0)
    pool.written[l] = 1
    set_lane_stats(B, l, new_stats())


@njit(nogil=True, cache=True)
def end_block(B, l, pool, point, config):
    """After a transient block: the window if the block repeated (window.settled) or the
    transient has reached max_transient_periods, else another block."""
    nb = pool.written[l] - 1
    pool.used[l] += nb
    pool.steady[l] = block_steady(pool.strobe[l], nb + 1, point, lane_stats(B, l), config)
    _next_segment(B, l, pool, config, next_block(config, pool.used[l], pool.steady[l]))


@njit(nogil=True, cache=True)
def _next_segment(B, l, pool, config, periods):
    """Lane ``l``'s next segment: a transient block of ``periods``, or its window for 0."""
    if periods > 0:
        start_block(B, l, pool, periods)
    else:
        start_window(B, l, pool, config)


@njit(nogil=True, cache=True)
def start_window(B, l, pool, config):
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
