"""A sweep point's time step and the reductions of its recorded window (both chunk kernels).

Each point runs ``transient_periods`` drive periods, then records ``record_periods`` more
(a whole number, so the drive harmonics fall on FFT bins: numerics §8). Its step is the
largest Δt_p ≤ dt that puts ``samples_per_period`` tip samples, and whole steps, in one
period 2π/ω, so stroboscopic samples are exact. :func:`finish_point` turns a point's
statistics and samples into its row of the chunk's ``ChunkOutputs``.
"""

import math

import numpy as np

from kernels import status
from kernels.containers import PARAM, RESOLVED_CONTACT, ChunkOutputs
from kernels.jit import njit
from kernels.step import contact_resolution, max_contact_force, max_penetration

# stroboscopic components compared by the period detector: tip, tip velocity, gap u₀ − x
N_STROBE_COMPONENTS = 3
# and kept in the maps: those and the slider x (a Poincaré section from the file alone)
N_STROBE_KEPT = 4


@njit(nogil=True, cache=True)
def detect_period(strobe, scale, period_max, tol):
    """Smallest n ≤ period_max with strobe[j] ≈ strobe[j + n] over the window's second half.

    ``strobe`` is (n_periods + 1, 3): tip, tip velocity and gap at each period boundary;
    ``scale`` their scales (``orbit_scale``: the orbit's size); "≈" is within ``tol``·scale in
    every component.
    Returns 0 when no such n exists (quasi-periodic or chaotic motion).
    """
    n_rows = strobe.shape[0]
    first = (n_rows - 1) // 2
    for n in range(1, period_max + 1):
        if first + n >= n_rows:
            break
        ok = True
        for j in range(first, n_rows - n):
            for c in range(N_STROBE_COMPONENTS):
                if abs(strobe[j, c] - strobe[j + n, c]) > tol * scale[c]:
                    ok = False
                    break
            if not ok:
                break
        if ok:
            return n
    return 0


@njit(nogil=True, cache=True)
def settled(strobe, n_rows, omega, tip_range, period_max, tol):
    """True if a transient block's stroboscopic (tip, tip velocity, gap) rows 0 … n_rows−1
    repeat with some period n ≤ period_max over the block's second half (detect_period),
    within ``tol`` × the tip's range over the block (× ω for the velocity): relative to the
    motion, so that a geometric approach to an orbit is judged by how close it has come,
    not by how fast it still moves."""
    return detect_period(strobe[:n_rows], orbit_scale(omega, tip_range), period_max, tol) > 0


@njit(nogil=True, cache=True)
def orbit_scale(omega, tip_range):
    """The scale of (tip, tip velocity, gap) in the period and steady tests: the orbit's
    size, the tip's range, for all three (× ω for the velocity)."""
    scale = np.empty(N_STROBE_COMPONENTS)
    size = max(tip_range, 1e-12)
    scale[0] = size
    scale[1] = omega * size
    scale[2] = size
    return scale


# blocks of the window whose exponent estimates give the standard error of the whole's (a
# chaotic window's scatter: 4 blocks of 6 periods gave 0.25 for Figure 3's exponent, whose
# estimates at Δt, Δt/2, Δt/4 spread by 1.1; 8 gave 0.85)
LYAPUNOV_BLOCKS = 8


@njit(nogil=True, cache=True)
def lyapunov_exponents(out, p, history, written, steps, dt, period):
    """Row p of the exponents and of their errors, from ``history``: the log-norm sums after
    each of the window's ``written`` renormalisations (one a drive period of ``steps``
    steps of ``dt``). The exponent is the last row per unit time. Its error is the larger of

    - the standard error of a mean of block means: the spread of the estimates of up to
      LYAPUNOV_BLOCKS consecutive blocks of the window over √blocks (each block whole orbits
      of a point found periodic with ``period`` n > 1, whose growth alternates with it);
    - half the range of the running estimate (the sums over the time so far) over the
      window's last block: where a complex pair of multipliers turns the tangent vector, its
      norm swings with the turn and the window's estimate carries the swing at its end,
      which blocks whose length is a whole number of half-turns all share unseen.

    NaN with fewer than two blocks."""
    span = period if period > 1 else 1
    orbits = written // span
    blocks = min(LYAPUNOV_BLOCKS, orbits)
    unit = steps * dt
    for j in range(history.shape[1]):
        if written == 0:
            out.lyapunov[p, j] = np.nan
            out.lyapunov_error[p, j] = np.nan
            continue
        final = history[written - 1, j] / (written * unit)
        out.lyapunov[p, j] = final
        if blocks < 2:
            out.lyapunov_error[p, j] = np.nan
            continue
        mean = 0.0
        square = 0.0
        for b in range(blocks):
            lo, hi = span * ((b * orbits) // blocks), span * (((b + 1) * orbits) // blocks)
            before = history[lo - 1, j] if lo > 0 else 0.0
            rate = (history[hi - 1, j] - before) / ((hi - lo) * unit)
            mean += rate
            square += rate * rate
        mean /= blocks
        spread = max(square / blocks - mean * mean, 0.0) * blocks / (blocks - 1)
        error = math.sqrt(spread / blocks)
        low = high = final
        for row in range(max(span * (((blocks - 1) * orbits) // blocks), 1) - 1, written - 1):
            running = history[row, j] / ((row + 1) * unit)
            low, high = min(low, running), max(high, running)
        out.lyapunov_error[p, j] = max(error, 0.5 * (high - low))


@njit(nogil=True, cache=True)
def finish_point(p, point, config, window, stats, samples, out):
    """Reduce one point's recorded window into row ``p`` of ``out`` (``ChunkOutputs``).

    ``point`` is its parameter row (``containers.PARAM``); ``config`` the chunk's
    ``ChunkConfig``; ``window`` the point's ``Window`` (Δt_p, status, slider at the
    window's start and end, transient periods, steady); ``stats`` the
    window's ``Stats``; ``samples`` (record_periods·S + 1, 3) holds (tip, tip velocity,
    slider) at the window's start and every period/S after. A fatal status gives NaN and
    period −1; a point whose transient did not settle (``summaries.steady`` = 0) has period 0:
    what its window repeats, if anything, is not its attractor.
    """
    omega, m, kappa = point[PARAM.omega], point[PARAM.m], point[PARAM.kappa]
    R, S = config.record_periods, config.samples_per_period
    code = window.code
    resolution = contact_resolution(kappa, m, config.M, window.dt)
    if code == status.OK and resolution > RESOLVED_CONTACT and stats.contact_steps > 0:
        code = status.UNDER_RESOLVED
    out.codes[p] = code
    out.time_step[p] = window.dt
    out.contact_resolution[p] = resolution
    out.transient_used[p] = window.transient_used
    out.steady[p] = window.steady
    if code in status.STOPPED:
        for values in (
            out.tip_amplitude, out.tip_rms, out.slider_range, out.slider_drift,
            out.impacts_per_period, out.contact_fraction, out.max_penetration,
            out.max_contact_force, out.mean_impact_velocity, out.max_impact_velocity,
            out.stick_fraction,
        ):  # fmt: skip
            values[p] = np.nan
        out.tips[p, :] = np.nan
        out.strobe[p, :, :] = np.nan
        out.periods[p] = -1
        out.final_beam[p, :, :] = np.nan
        out.final_slider[p, :] = np.nan
        out.lyapunov[p, :] = np.nan
        out.lyapunov_error[p, :] = np.nan
        return
    duration = R * 2.0 * math.pi / omega
    n_steps = stats.steps
    out.tip_amplitude[p] = 0.5 * (stats.tip_max - stats.tip_min)
    out.tip_rms[p] = math.sqrt(stats.tip_sq / n_steps)
    out.slider_range[p] = stats.x_max - stats.x_min
    out.slider_drift[p] = (window.x_end - window.x_start) / duration
    out.impacts_per_period[p] = stats.impacts / R
    out.contact_fraction[p] = stats.contact_steps / n_steps
    out.max_penetration[p] = max_penetration(stats, kappa)
    out.max_contact_force[p] = max_contact_force(stats)
    out.mean_impact_velocity[p] = stats.impact_speed_sum / max(stats.impacts, 1.0)
    out.max_impact_velocity[p] = stats.impact_speed_max
    out.stick_fraction[p] = stats.stick_steps / n_steps
    n_samples = R * S
    # tip samples t_start + iP/S, i = 0 … n_samples − 1: exactly record_periods periods
    for i in range(n_samples):
        out.tips[p, i] = samples[i, 0]
    # stroboscopic samples at t_start + jP, j = 0 … record_periods: tip, tip velocity, gap
    strobe = out.strobe[p]
    for j in range(R + 1):
        row = samples[j * S]
        strobe[j, 0] = row[0]
        strobe[j, 1] = row[1]
        strobe[j, 2] = row[0] - row[2]
        strobe[j, 3] = row[2]
    # the period test's scale is the orbit's size, the tip's range over the window (× ω for
    # the velocity), for every component: "repeats" then means "within period_tol of the
    # orbit", what the orbit diagram can show; a component's own range (the gap's grows with
    # a drifting slider, a nearly still one's is tiny) would loosen or tighten it unseen
    lo, hi = np.inf, -np.inf
    for i in range(n_samples + 1):
        lo = min(lo, samples[i, 0])
        hi = max(hi, samples[i, 0])
    scale = orbit_scale(omega, hi - lo)
    period = detect_period(strobe, scale, config.period_max, config.period_tol)
    out.periods[p] = period if window.steady else 0


def chunk_outputs(
    n: int, record_periods: int, samples_per_period: int, M: int, lyapunov_count: int = 0
) -> ChunkOutputs:
    """The ``ChunkOutputs`` for n points, to be filled by a chunk kernel."""
    scalars = [np.empty(n) for _ in range(ChunkOutputs._fields.index("tips"))]  # per point
    return ChunkOutputs(
        *scalars,
        tips=np.empty((n, record_periods * samples_per_period)),
        strobe=np.empty((n, record_periods + 1, N_STROBE_KEPT)),
        periods=np.empty(n, dtype=np.int32),
        codes=np.empty(n, dtype=np.int8),
        transient_used=np.empty(n, dtype=np.int32),
        steady=np.empty(n, dtype=np.int8),
        final_beam=np.empty((n, 3, M)),
        final_slider=np.empty((n, 4)),
        lyapunov=np.empty((n, lyapunov_count)),
        lyapunov_error=np.empty((n, lyapunov_count)),
    )
