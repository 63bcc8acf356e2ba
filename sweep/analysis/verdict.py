"""A verdict per point that a reader can trust (numerics §11): behaviour or numerical noise?

``dt_sensitive`` compares a point with its refined runs (Δt/2, and Δt/4 with
``refine_levels = 2``, each started from the base run's final state): it is set where the
period changes, the leading Floquet multiplier crosses the unit circle or moves by more
than ``refine_tol`` of its size, or an exponent moves by more than its statistical error (3
standard errors of the difference) plus ``refine_tol`` of its size, and
``dt_sensitive_reason`` says which. Chaos changes its amplitude with Δt, as chaos does;
that is not a flag. ``regime`` then says what a point is, from its status, the refinement,
its impacts, its period and its leading exponent with that exponent's error
(``lyapunov_error``): never from the sign of a raw exponent alone.
"""

from __future__ import annotations

import numpy as np

from kernels import N_STROBE_COMPONENTS, detect_period, orbit_scale, status
from sweep.periodic import NEUTRAL_MARGIN
from sweep.variables import (
    BEHAVIOUR_CHANGED,
    CHAOTIC,
    EXPONENT_MOVED,
    INVALID,
    MULTIPLIER_MOVED,
    NEUTRAL,
    NOT_SETTLED,
    ONE_RUN_FAILED,
    PERIOD_CHANGED,
    PERIODIC,
    SIGN_CHANGED,
    STABILITY_CHANGED,
    UNRESOLVED,
)

# errors of the exponent that separate a sign from 0
SIGMAS = 3.0


def crosses_unit_circle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """True where one modulus is beyond 1 + NEUTRAL_MARGIN and the other is not, and they
    differ by more than the margin (a heavy slider's 1.0000 is neither)."""
    limit = 1.0 + NEUTRAL_MARGIN
    with np.errstate(invalid="ignore"):
        return ((a > limit) != (b > limit)) & (np.abs(a - b) > NEUTRAL_MARGIN)


def exponents_moved(lam, err, lam2, err2, tol: float) -> np.ndarray:
    """True where some exponent moves by more than its error (SIGMAS standard errors of the
    difference: both runs' combined, so that a chaotic window's scatter is not a flag) plus
    ``tol`` of its size; (n, k) arrays in, (n,) out."""
    with np.errstate(invalid="ignore"):
        bound = SIGMAS * np.hypot(np.nan_to_num(err), np.nan_to_num(err2))
        bound = bound + tol * np.maximum(np.abs(lam), np.abs(lam2))
        moved = np.abs(lam2 - lam) > bound
    return (moved & np.isfinite(lam) & np.isfinite(lam2)).any(axis=1)


def sign_class(lam: np.ndarray, err: np.ndarray) -> np.ndarray:
    """+1, 0 or −1: the exponent above, within or below SIGMAS errors of 0 (the regime's
    test); 0 where unknown."""
    with np.errstate(invalid="ignore"):
        bound = SIGMAS * np.nan_to_num(err)
        return np.where(lam > bound, 1, np.where(lam < -bound, -1, 0))


def window_periods(strobe, tips, omega, periods, period_max: int, tol: float, only=None):
    """The period each point's window repeats with, settled or not: the kernel's test
    (``kernels.detect_period`` on the window's strobes, on the scale of the tip's range over
    it) without its requirement that the transient passed the steady test (the kernel's
    ``periods`` are 0 there). A refined run from the base run's final state that repeats
    within ``period_tol`` of the orbit but not within ``steady_tol`` (a stiff stop's 2e-6
    jitter) agrees on the period; ``periods`` where the run stopped (−1), and outside the
    points ``only`` (a mask) where it is given."""
    out = np.asarray(periods).copy()
    todo = out >= 0 if only is None else (out >= 0) & only
    for p in np.flatnonzero(todo):
        rows = np.ascontiguousarray(strobe[p, :, :N_STROBE_COMPONENTS])
        if not np.isfinite(rows).all() or not np.isfinite(tips[p]).all():
            continue
        span = float(tips[p].max() - tips[p].min()) if tips.shape[1] else 0.0
        out[p] = detect_period(rows, orbit_scale(float(omega[p]), span), period_max, tol)
    return out


def dt_sensitive_reason(base: dict, refined: list[dict], tol: float) -> np.ndarray:
    """Why each point's refined runs (dicts of ``period``, ``lyapunov``, ``lyapunov_error``,
    ``tip_amplitude`` and optionally ``floquet_modulus``) disagree with its base run, as the
    bits of ``flags.DT_REASONS`` (0: they agree): the period changes, |μ| crosses 1, an
    exponent moves (``exponents_moved``), only one of the two failed, or |μ| moves by more
    than ``tol`` of its size (second order: the base run's |μ| is then off by about 4/3 of
    that, beyond what a verdict should quote unflagged)."""
    reason = np.zeros(base["period"].shape, dtype=np.int8)
    for fine in refined:
        reason[base["period"] != fine["period"]] |= PERIOD_CHANGED
        failed = np.isnan(base["tip_amplitude"]) != np.isnan(fine["tip_amplitude"])
        reason[failed] |= ONE_RUN_FAILED
        moved = exponents_moved(
            base["lyapunov"], base["lyapunov_error"], fine["lyapunov"],
            fine["lyapunov_error"], tol,
        )  # fmt: skip
        reason[moved] |= EXPONENT_MOVED
        if base["lyapunov"].shape[1]:
            sign = sign_class(base["lyapunov"][:, 0], base["lyapunov_error"][:, 0])
            fine_sign = sign_class(fine["lyapunov"][:, 0], fine["lyapunov_error"][:, 0])
            reason[moved & (sign != fine_sign)] |= SIGN_CHANGED
        if "floquet_modulus" in base:
            mu, mu_fine = base["floquet_modulus"], fine["floquet_modulus"]
            reason[crosses_unit_circle(mu, mu_fine)] |= STABILITY_CHANGED
            with np.errstate(invalid="ignore"):
                shifted = np.abs(mu_fine - mu) > tol * np.fmax(np.abs(mu), np.abs(mu_fine))
            reason[shifted] |= MULTIPLIER_MOVED
    return reason


def regime(result: dict) -> np.ndarray:
    """The ``regime`` flag of each point (REGIMES, decided in the order of REGIME_RULES'
    precedence: invalid, unresolved, then what the motion is) from the map variables of
    ``result``: status, steady, period, impacts_per_period, and when present lyapunov and
    lyapunov_error (the leading exponent), dt_sensitive and floquet_modulus."""
    codes = result["status"]
    n = codes.shape[0]
    lam = result["lyapunov"][:, 0] if "lyapunov" in result and result["lyapunov"].shape[1] else None
    err = np.nan_to_num(result["lyapunov_error"][:, 0]) if lam is not None else None
    impacts = np.nan_to_num(result["impacts_per_period"]) > 0
    settled = (result["steady"] == 1) & (result["period"] >= 1)
    out = np.full(n, NOT_SETTLED, dtype=np.int8)
    if lam is None:
        out[settled & impacts] = PERIODIC
        out[~impacts] = NEUTRAL
    else:
        with np.errstate(invalid="ignore"):
            above = lam > SIGMAS * err
            below = lam < -SIGMAS * err
        near_zero = ~above & ~below
        out[settled & below] = PERIODIC
        out[near_zero] = NEUTRAL
        out[settled & above] = NEUTRAL  # a settled orbit cannot grow: a near-neutral mode
        out[~settled & above & impacts] = CHAOTIC
        out[~impacts] = NEUTRAL
    contradiction = np.zeros(n, dtype=bool)
    if "floquet_modulus" in result:  # a settled orbit's own multipliers (sweep.periodic.floquet)
        mu = result["floquet_modulus"]
        known = settled & impacts & np.isfinite(mu)
        with np.errstate(invalid="ignore"):
            stable, neutral = mu < 1.0 - NEUTRAL_MARGIN, np.abs(mu - 1.0) <= NEUTRAL_MARGIN
            growing = lam > SIGMAS * err if lam is not None else np.zeros(n, dtype=bool)
            contradiction = known & ((mu > 1.0 + NEUTRAL_MARGIN) | (stable & growing))
        out[known & stable] = PERIODIC
        out[known & neutral] = NEUTRAL
    if "dt_sensitive_reason" in result:  # a number that moved is flagged, not undecided
        contradiction |= (result["dt_sensitive_reason"] & BEHAVIOUR_CHANGED) != 0
    elif "dt_sensitive" in result:
        contradiction |= result["dt_sensitive"] == 1
    out[contradiction] = UNRESOLVED
    out[codes != status.OK] = INVALID
    return out
