"""A chunk of sweep points in one Numba call, one point after the other (the reference).

Each point runs the schedule of ``kernels.point.schedule`` with ``single_run.advance``: its
transient in blocks until its stroboscopic state repeats or ``max_transient_periods`` is
reached, then its recorded window, then its reductions. The points of a line
(``containers.Lines``) run in its order, each from the final state of the one before it
(numerics §10, ``constants.restart``). ``kernels.lanes.pool.run_chunk_batched`` computes the same
bits with eight lines in lockstep and is what sweeps run; this kernel is what it is checked
against (``tests/test_batch.py``).
"""

import numpy as np

from kernels import cancel, status
from kernels.containers import COLUMN, PARAM, Numerics, Record, Window
from kernels.jit import njit
from kernels.point import single_run
from kernels.point.schedule import block_steady, finish, first_block, next_block, stopped
from kernels.point.summaries import N_STROBE_COMPONENTS
from kernels.point.time_step import point_steps
from kernels.step import new_stats, new_tangents, no_events, point_model, prepare, restart, sample


@njit(nogil=True, cache=True)
def write_final(out, p, state):
    """Row ``p`` of the outputs' final state: u, v, a and x, ẋ, ẍ, fc."""
    out.final_beam[p, 0, :] = state.u
    out.final_beam[p, 1, :] = state.v
    out.final_beam[p, 2, :] = state.a
    out.final_slider[p, 0] = state.x
    out.final_slider[p, 1] = state.xd
    out.final_slider[p, 2] = state.xa
    out.final_slider[p, 3] = state.fc


@njit(nogil=True, cache=True)
def run_chunk(points, config, lines, starts, out, stop):
    """Run every line of a chunk, and the points of each line in order, with the single-run
    kernel.

    points: (n, N_PARAMS) parameter rows (``containers.PARAM``); config: the
    ``ChunkConfig``; lines: the ``Lines``; starts: the ``Starts`` (given initial states);
    out: the ``ChunkOutputs`` it fills; ``stop``: a ``kernels.cancel`` flag, read before
    each point. Returns 1 if the flag stopped the chunk part-way, 0 when every point is done.
    """
    M, S, R = config.M, config.samples_per_period, config.record_periods
    B = config.transient_periods
    n_samples = R * S
    rows = np.empty((n_samples, len(COLUMN)))
    block_rows = np.empty((max(B, 1), len(COLUMN)))
    strobe = np.empty((B + 1, N_STROBE_COMPONENTS))
    first = np.empty(len(COLUMN))
    window_samples = np.empty((n_samples + 1, 3))
    no_snaps = np.empty((0, M + 1))
    no_row = np.empty(0)
    scratch = (np.empty(M), np.empty(M))
    carried = (np.empty(M), np.empty(M), np.empty(M))
    for j in range(lines.first.shape[0] - 1):
        have = False  # a carried state from the line's previous point
        cx = cxd = cxa = cfc = 0.0
        for at in range(lines.first[j], lines.first[j + 1]):
            p = lines.order[at]
            if cancel.raised(stop):
                return 1
            point = points[p]
            dtp, steps = point_steps(
                point, config.dt, S, M, config.max_resolution, config.step_divisor
            )
            numerics = Numerics(M, dtp, config.alpha, config.scheme, config.forcing)
            k, factors, state = prepare(point_model(point), numerics)
            if have:
                state = restart(k, state, carried, (cx, cxd, cxa, cfc))
            elif starts.index[p] >= 0:
                g = starts.index[p]
                beam, sl = starts.beam[g], starts.slider[g]
                state = restart(k, state, (beam[0], beam[1], beam[2]), (sl[0], sl[1], sl[2], sl[3]))
            tangents = new_tangents(config.lyapunov_count, M, steps, R, point[PARAM.a2])
            state, code, used, steady = _transient(
                k, factors, state, tangents, steps, config, point, strobe, block_rows
            )
            stats = new_stats()
            x_start = state.x
            sample(k, factors, state, False, first, no_row, scratch)
            if not stopped(code):
                window = Record(steps // S, rows, no_snaps, False, *no_events())
                tangents.counting[0] = 1  # the exponents are the window's
                state, stats, code2 = single_run.advance(
                    k, factors, state, n_samples * (steps // S), window, stats, tangents
                )
                if code2 != status.OK:
                    code = code2
            _window_samples(first, rows, n_samples, window_samples)
            ends = Window(dtp, code, x_start, state.x, used, steady)
            exponents = (tangents.history, tangents.written[0], steps)
            have = finish(p, point, config, ends, stats, window_samples, exponents, out)
            if have:
                write_final(out, p, state)
                carried[0][:] = state.u
                carried[1][:] = state.v
                carried[2][:] = state.a
                cx, cxd, cxa, cfc = state.x, state.xd, state.xa, state.fc
    return 0


@njit(nogil=True, cache=True)
def _transient(k, factors, state, tangents, steps, config, point, strobe, block_rows):
    """A point's transient: blocks of ``transient_periods`` periods, each ended by the
    steady-state test on its stroboscopic samples, up to ``max_transient_periods`` (numerics
    §10). Returns (state, code, periods used, steady)."""
    no_snaps = np.empty((0, config.M + 1))
    code = status.OK
    used = 0
    steady = 0
    nb = first_block(config)
    while nb > 0:
        strobe[0, 0], strobe[0, 1] = state.u[0], state.v[0]
        strobe[0, 2] = state.u[0] - state.x
        block = Record(steps, block_rows[:nb], no_snaps, False, *no_events())
        state, st, c = single_run.advance(
            k, factors, state, nb * steps, block, new_stats(), tangents
        )
        if c != status.OK:
            code = c
            if stopped(c):
                break  # the block did not end: not counted (as in batch)
        used += nb
        for i in range(nb):
            tip = block_rows[i, COLUMN.tip]
            strobe[i + 1, 0] = tip
            strobe[i + 1, 1] = block_rows[i, COLUMN.tip_velocity]
            strobe[i + 1, 2] = tip - block_rows[i, COLUMN.slider]
        steady = block_steady(strobe, nb + 1, point, st, config)
        nb = next_block(config, used, steady)
    return state, code, used, steady


@njit(nogil=True, cache=True)
def _window_samples(first, rows, n_samples, window_samples):
    """The window's tip, tip velocity and slider rows: its start, then every sample."""
    for c, column in enumerate((COLUMN.tip, COLUMN.tip_velocity, COLUMN.slider)):
        window_samples[0, c] = first[column]
        for i in range(n_samples):
            window_samples[i + 1, c] = rows[i, column]
