"""A chunk of sweep points in one Numba call, one point after the other (the reference).

Each point: ``hht.advance`` over its transient, then over its recorded window, then the
reductions of ``kernels.window``. ``kernels.batch.run_chunk_batched`` computes the same bits
with eight points in lockstep and is what sweeps run; this kernel is what it is checked
against (``tests/test_batch.py``).
"""

import numpy as np
from numba import njit

from kernels import cancel, hht, status
from kernels.constants import prepare
from kernels.containers import COLUMN, Model, Numerics, Record, Window, new_stats
from kernels.window import finish_point, point_time_step


@njit(nogil=True, cache=True)
def point_model(point, config):
    """The ``Model`` of sweep point (ω, m, κ, d) of a chunk (``ChunkConfig``)."""
    c = config
    return Model(point[0], c.E, point[1], point[2], point[3], c.g1, c.g2, c.x0, c.xdot0, c.a2)


@njit(nogil=True, cache=True)
def run_chunk(points, config, out, stop):
    """Run every point of a chunk one after the other with the single-run kernel.

    points: (n, 4) of (omega, m, kappa, d); config: the ``ChunkConfig``; out: the
    ``ChunkOutputs`` it fills; ``stop``: a ``kernels.cancel`` flag, read before each point.
    Returns 1 if the flag stopped the chunk part-way, 0 when every point is done.
    """
    M, S, R = config.M, config.samples_per_period, config.record_periods
    n_samples = R * S
    rows = np.empty((n_samples, len(COLUMN)))
    first = np.empty(len(COLUMN))
    window_samples = np.empty((n_samples + 1, 3))
    no_snaps = np.empty((0, M + 1))
    no_row = np.empty(0)
    no_samples = np.empty((0, len(COLUMN)))
    scratch = (np.empty(M), np.empty(M))
    for p in range(points.shape[0]):
        if cancel.raised(stop):
            return 1
        omega, m, kappa = points[p, 0], points[p, 1], points[p, 2]
        dtp, steps = point_time_step(omega, config.dt, S, kappa, m, M, config.max_resolution)
        numerics = Numerics(M, dtp, config.alpha, config.scheme, config.forcing)
        k, factors, state = prepare(point_model(points[p], config), numerics)
        transient = Record(steps, no_samples, no_snaps, False)
        state, _, code = hht.advance(
            k, factors, state, config.transient_periods * steps, transient, new_stats()
        )
        stats = new_stats()
        x_start = state.x
        hht.sample(k, factors, state, False, first, no_row, scratch)
        if code not in (status.NONFINITE, status.STAGGERED_UNSTABLE):
            window = Record(steps // S, rows, no_snaps, False)
            state, stats, code2 = hht.advance(
                k, factors, state, n_samples * (steps // S), window, stats
            )
            if code2 != status.OK:
                code = code2
        for j, column in enumerate((COLUMN.tip, COLUMN.tip_velocity, COLUMN.slider)):
            window_samples[0, j] = first[column]
            for i in range(n_samples):
                window_samples[i + 1, j] = rows[i, column]
        ends = Window(dtp, code, x_start, state.x)
        finish_point(p, points[p], config, ends, stats, window_samples, out)
    return 0
