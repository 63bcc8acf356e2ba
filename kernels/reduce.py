"""A chunk of sweep points in one Numba call, one point after the other (the reference).

Each point: ``hht.advance`` over its transient, then over its recorded window, then the
reductions of ``kernels.window``. ``kernels.batch.run_chunk_batched`` computes the same bits
with eight points in lockstep and is what sweeps run; this module re-exports it and the
window helpers, so callers need one import.
"""

import numpy as np
from numba import njit

from kernels import cancel, hht, status
from kernels.batch import run_chunk_batched
from kernels.window import (
    N_STROBE_COMPONENTS,
    N_SUMMARY,
    detect_period,
    finish_point,
    point_time_step,
    total_steps,
)


@njit(nogil=True, cache=True)
def run_chunk(
    points,
    fixed,
    M,
    scheme,
    forcing,
    alpha,
    dt,
    transient_periods,
    record_periods,
    samples_per_period,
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
    """Run every point of a chunk one after the other with the single-run kernel.

    points: (n, 4) of (omega, m, kappa, d); fixed: (E, g1, g2, x0, xdot0, a2).
    Outputs: tips (n, record_periods·samples_per_period) tip samples of the window;
    summary (n, N_SUMMARY); strobe (n, record_periods + 1, 3); periods (n,); codes (n,).
    ``stop``: a ``kernels.cancel`` flag, read before each point; returns 1 if it stopped
    the chunk part-way, 0 when every point is done.
    The reference for :func:`run_chunk_batched`, which gives the same bits faster.
    """
    E, g1, g2, x0, xdot0, a2 = fixed[0], fixed[1], fixed[2], fixed[3], fixed[4], fixed[5]
    S = samples_per_period
    n_samples = record_periods * S
    rows = np.empty((n_samples, hht.N_FIELDS))
    first = np.empty(hht.N_FIELDS)
    window_samples = np.empty((n_samples + 1, 3))
    no_snaps = np.empty((0, M + 1))
    no_row = np.empty(0)
    no_samples = np.empty((0, hht.N_FIELDS))
    scratch_a = np.empty(M)
    scratch_b = np.empty(M)
    for p in range(points.shape[0]):
        if cancel.raised(stop):
            return 1
        omega, m, kappa, d = points[p, 0], points[p, 1], points[p, 2], points[p, 3]
        dtp, steps = point_time_step(omega, dt, S, kappa, m, M, max_resolution)
        k, lu, w, fa, fb, st, u, v, a = hht.prepare(
            M, a2, d, m, kappa, g1, g2, E, omega, x0, xdot0, alpha, dtp, scheme, forcing
        )
        code = hht.advance(
            k,
            st,
            u,
            v,
            a,
            lu,
            w,
            fa,
            fb,
            transient_periods * steps,
            steps,
            no_samples,
            no_snaps,
            hht.new_stats(),
            False,
        )
        stats = hht.new_stats()
        x_start = st[hht.S_X]
        hht.sample_state(k, st, u, v, a, fa, fb, False, first, no_row, scratch_a, scratch_b)
        if code not in (status.NONFINITE, status.STAGGERED_UNSTABLE):
            code2 = hht.advance(
                k,
                st,
                u,
                v,
                a,
                lu,
                w,
                fa,
                fb,
                n_samples * (steps // S),
                steps // S,
                rows,
                no_snaps,
                stats,
                False,
            )
            if code2 != status.OK:
                code = code2
        window_samples[0, 0] = first[hht.F_TIP]
        window_samples[0, 1] = first[hht.F_TIP_VEL]
        window_samples[0, 2] = first[hht.F_SLIDER]
        for i in range(n_samples):
            window_samples[i + 1, 0] = rows[i, hht.F_TIP]
            window_samples[i + 1, 1] = rows[i, hht.F_TIP_VEL]
            window_samples[i + 1, 2] = rows[i, hht.F_SLIDER]
        finish_point(
            p,
            points[p],
            M,
            dtp,
            code,
            stats,
            x_start,
            st[hht.S_X],
            window_samples,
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
    return 0


__all__ = [
    "run_chunk",
    "run_chunk_batched",
    "detect_period",
    "finish_point",
    "point_time_step",
    "total_steps",
    "N_SUMMARY",
    "N_STROBE_COMPONENTS",
]
