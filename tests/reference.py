"""An independent integrator for the same semi-discrete system: classical RK4, written
from numerics §1–3 without any code from kernels/ (style §7)."""

import functools
import math
import time

import numba
import numpy as np
from numba import njit, prange

from tests.conftest import dense_H


@njit(cache=True)
def _rhs(t, y, H, a2, dbar, m, kappa, g1, g2, E, omega, out):
    M = H.shape[0]
    h = 1.0 / M
    u = y[:M]
    v = y[M : 2 * M]
    x = y[2 * M]
    s = u[0] - x
    fc = kappa * (max(s - g2, 0.0) - max(-s - g1, 0.0))
    phi = E * math.sin(omega * t)
    phid = E * omega * math.cos(omega * t)
    g = (a2 * phi + dbar * phid) * M**4  # clamp column of the stencil times u_M = φ
    for i in range(M):
        acc = 0.0
        for j in range(max(0, i - 2), min(M, i + 3)):
            acc += H[i, j] * (a2 * u[j] + dbar * v[j])
        out[i] = v[i]
        out[M + i] = acc
    out[2 * M - 2] -= g
    out[2 * M - 1] += 4.0 * g
    out[M] -= (2.0 / h) * fc
    out[2 * M] = y[2 * M + 1]
    out[2 * M + 1] = fc / m


@njit(cache=True)
def _rk4(H, a2, dbar, m, kappa, g1, g2, E, omega, dt, n_steps, every):
    M = H.shape[0]
    n = 2 * M + 2
    y = np.zeros(n)
    # beam at rest, support starting at φ(0) = 0
    k1, k2, k3, k4, tmp = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    tips = np.empty(n_steps // every + 1)
    tips[0] = 0.0
    for step in range(n_steps):
        t = step * dt
        _rhs(t, y, H, a2, dbar, m, kappa, g1, g2, E, omega, k1)
        for i in range(n):
            tmp[i] = y[i] + 0.5 * dt * k1[i]
        _rhs(t + 0.5 * dt, tmp, H, a2, dbar, m, kappa, g1, g2, E, omega, k2)
        for i in range(n):
            tmp[i] = y[i] + 0.5 * dt * k2[i]
        _rhs(t + 0.5 * dt, tmp, H, a2, dbar, m, kappa, g1, g2, E, omega, k3)
        for i in range(n):
            tmp[i] = y[i] + dt * k3[i]
        _rhs(t + dt, tmp, H, a2, dbar, m, kappa, g1, g2, E, omega, k4)
        for i in range(n):
            y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        if (step + 1) % every == 0:
            tips[(step + 1) // every] = y[0]
    return tips


def rk4_tip(*, omega, E, m, kappa, d, g1, g2, M, T, dt, output_dt, a2=300.0):
    """Tip u(0,t) at t = 0, output_dt, …, T by RK4 (consistent forcing, slider from rest)."""
    H = dense_H(M)
    n_steps = round(T / dt)
    every = round(output_dt / dt)
    return _rk4(H, a2, a2 * d, m, kappa, g1, g2, E, omega, dt, n_steps, every)


# ---------------------------------------------------------------------------------------------
# Periodic orbits of the ODE: the RK4 stroboscopic map, Newton on it, Floquet multipliers.
# Written from numerics §1–3, §9, §12 with NumPy/SciPy and Numba only (nothing from kernels/ or
# sweep/), so that it can judge the kernels' tangent code (numerics §11).
#
# State y = (u_0 … u_{M−1}, v_0 … v_{M−1}, x, ẋ): 2M + 2 numbers, true coordinates.
# ---------------------------------------------------------------------------------------------

DEFAULT_PARAMS = {
    "omega": 75.0,
    "E": 0.05,
    "m": 0.1,
    "kappa": 1e5,
    "d": 0.001,
    "g1": 0.1,
    "g2": 0.1,
    "a2": 300.0,
    "M": 25,
}


def make_params(params=None, **overrides) -> dict:
    """A full parameter dict: DEFAULT_PARAMS, then ``params``, then ``overrides``."""
    out = dict(DEFAULT_PARAMS)
    for extra in (params or {}), overrides:
        unknown = set(extra) - set(DEFAULT_PARAMS)
        if unknown:
            raise ValueError(f"unknown parameters {sorted(unknown)}; known: {sorted(out)}")
        out.update(extra)
    out["M"] = int(out["M"])
    return out


def drive_period(params) -> float:
    return 2.0 * math.pi / make_params(params)["omega"]


def _bands(M: int) -> np.ndarray:
    """ℍ (with 1/h⁴) as (M, 5): column k holds ℍ[i, i − 2 + k], 0 outside the matrix."""
    H = dense_H(M)
    B = np.zeros((M, 5))
    for i in range(M):
        for k in range(5):
            j = i - 2 + k
            if 0 <= j < M:
                B[i, k] = H[i, j]
    return B


@njit(cache=True)
def _rhs_lanes(t, Y, B, a2, dbar, m, kappa, g1, g2, E, omega, W, out):
    """RK4 right-hand side for states stored as columns: Y, out are (2M + 2, lanes)."""
    M = B.shape[0]
    h = 1.0 / M
    S = Y.shape[1]
    g = (a2 * E * math.sin(omega * t) + dbar * E * omega * math.cos(omega * t)) * M**4
    for i in range(M):
        for s in range(S):
            W[i, s] = a2 * Y[i, s] + dbar * Y[M + i, s]
            out[i, s] = Y[M + i, s]
    for i in range(M):
        if 2 <= i < M - 2:  # interior: all five bands, one fused pass over the lanes
            c0, c1, c2, c3, c4 = B[i, 0], B[i, 1], B[i, 2], B[i, 3], B[i, 4]
            for s in range(S):
                out[M + i, s] = (
                    c0 * W[i - 2, s] + c1 * W[i - 1, s] + c2 * W[i, s]
                    + c3 * W[i + 1, s] + c4 * W[i + 2, s]
                )  # fmt: skip
        else:
            for s in range(S):
                acc = 0.0
                for k in range(5):
                    j = i - 2 + k
                    if 0 <= j < M:
                        acc += B[i, k] * W[j, s]
                out[M + i, s] = acc
    for s in range(S):
        out[2 * M - 2, s] -= g
        out[2 * M - 1, s] += 4.0 * g
        gap = Y[0, s] - Y[2 * M, s]
        fc = kappa * (max(gap - g2, 0.0) - max(-gap - g1, 0.0))
        out[M, s] -= (2.0 / h) * fc
        out[2 * M, s] = Y[2 * M + 1, s]
        out[2 * M + 1, s] = fc / m


@njit(cache=True)
def _rhs_one(t, y, B, a2, dbar, m, kappa, g1, g2, E, omega, w, out):
    """_rhs_lanes for one state (1-D y, out): the lane loops' set-up costs more than the
    arithmetic at one lane."""
    M = B.shape[0]
    h = 1.0 / M
    g = (a2 * E * math.sin(omega * t) + dbar * E * omega * math.cos(omega * t)) * M**4
    for i in range(M):
        w[i] = a2 * y[i] + dbar * y[M + i]
        out[i] = y[M + i]
    out[M] = B[0, 2] * w[0] + B[0, 3] * w[1] + B[0, 4] * w[2]
    out[M + 1] = B[1, 1] * w[0] + B[1, 2] * w[1] + B[1, 3] * w[2] + B[1, 4] * w[3]
    for i in range(2, M - 2):
        out[M + i] = (
            B[i, 0] * w[i - 2] + B[i, 1] * w[i - 1] + B[i, 2] * w[i]
            + B[i, 3] * w[i + 1] + B[i, 4] * w[i + 2]
        )  # fmt: skip
    i = M - 2
    out[M + i] = B[i, 0] * w[i - 2] + B[i, 1] * w[i - 1] + B[i, 2] * w[i] + B[i, 3] * w[i + 1]
    i = M - 1
    out[M + i] = B[i, 0] * w[i - 2] + B[i, 1] * w[i - 1] + B[i, 2] * w[i]
    out[2 * M - 2] -= g
    out[2 * M - 1] += 4.0 * g
    gap = y[0] - y[2 * M]
    fc = kappa * (max(gap - g2, 0.0) - max(-gap - g1, 0.0))
    out[M] -= (2.0 / h) * fc
    out[2 * M] = y[2 * M + 1]
    out[2 * M + 1] = fc / m


@njit(cache=True)
def _step_one(t, dt, y, out, B, a2, dbar, m, kappa, g1, g2, E, omega, w, k1, k2, k3, k4, tmp):
    """One classical RK4 step of length dt from (t, y) into out (y is left as it is)."""
    n = y.size
    half = 0.5 * dt
    _rhs_one(t, y, B, a2, dbar, m, kappa, g1, g2, E, omega, w, k1)
    for i in range(n):
        tmp[i] = y[i] + half * k1[i]
    _rhs_one(t + half, tmp, B, a2, dbar, m, kappa, g1, g2, E, omega, w, k2)
    for i in range(n):
        tmp[i] = y[i] + half * k2[i]
    _rhs_one(t + half, tmp, B, a2, dbar, m, kappa, g1, g2, E, omega, w, k3)
    for i in range(n):
        tmp[i] = y[i] + dt * k3[i]
    _rhs_one(t + dt, tmp, B, a2, dbar, m, kappa, g1, g2, E, omega, w, k4)
    sixth = dt / 6.0
    for i in range(n):
        out[i] = y[i] + sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])


@njit(cache=True)
def _region(gap, g1, g2):
    """−1: against the lower stop, 0: free, +1: against the upper stop."""
    if gap > g2:
        return 1
    if gap < -g1:
        return -1
    return 0


@njit(cache=True)
def _hermite_root(s0, m0, s1, m1, level):
    """θ in [0, 1] where the cubic Hermite interpolant of the gap (values s0, s1, slopes
    m0, m1 per unit θ) reaches level; s0 − level and s1 − level have opposite signs.
    Safeguarded Newton, iterated to round-off (a smooth function of the data)."""
    lo, hi = 0.0, 1.0
    f_lo = s0 - level
    theta = f_lo / (f_lo - (s1 - level)) if f_lo != s1 - level else 0.5
    for _ in range(60):
        t2 = theta * theta
        t3 = t2 * theta
        f = (
            (2 * t3 - 3 * t2 + 1) * s0 + (t3 - 2 * t2 + theta) * m0
            + (3 * t2 - 2 * t3) * s1 + (t3 - t2) * m1 - level
        )  # fmt: skip
        df = (
            (6 * t2 - 6 * theta) * (s0 - s1)
            + (3 * t2 - 4 * theta + 1) * m0
            + (3 * t2 - 2 * theta) * m1
        )
        if (f < 0.0) == (f_lo < 0.0):
            lo = theta
        else:
            hi = theta
        new = theta - f / df if df != 0.0 else 0.5 * (lo + hi)
        if not (lo < new < hi):
            new = 0.5 * (lo + hi)
        if abs(new - theta) <= 1e-15:
            return new
        theta = new
    return theta


@njit(cache=True)
def _split_step(t, dt, y0, y1, B, a2, dbar, m, kappa, g1, g2, E, omega, w, k1, k2, k3, k4, tmp,
                cur):  # fmt: skip
    """The step from (t, y0) was taken whole into y1 and its contact region changed: redo it
    split at the crossing time(s), so that fc is one linear branch on every sub-step and RK4
    keeps its order there (numerics §11). The crossing θ is the root of the gap's cubic Hermite
    interpolant between the ends of the (sub-)step. y1 gets the split result."""
    M = B.shape[0]
    if g1 == 0.0 and g2 == 0.0:
        return  # fc = κ(u₀ − x): linear, no kink
    n = y0.size
    for i in range(n):
        cur[i] = y0[i]
    ra = _region(cur[0] - cur[2 * M], g1, g2)
    tau = 0.0
    for _ in range(4):
        sb = y1[0] - y1[2 * M]
        rb = _region(sb, g1, g2)
        if rb == ra:
            return
        if ra == 0:
            level = g2 if rb > 0 else -g1
            new_region = 1 if rb > 0 else -1
        else:
            level = g2 if ra > 0 else -g1
            new_region = 0
        rem = dt - tau
        sa = cur[0] - cur[2 * M]
        theta = _hermite_root(
            sa, rem * (cur[M] - cur[2 * M + 1]), sb, rem * (y1[M] - y1[2 * M + 1]), level
        )
        sub = theta * rem
        _step_one(t + tau, sub, cur, y1, B, a2, dbar, m, kappa, g1, g2, E, omega, w, k1, k2, k3,
                  k4, tmp)  # fmt: skip
        for i in range(n):
            cur[i] = y1[i]
        tau += sub
        ra = new_region
        _step_one(t + tau, dt - tau, cur, y1, B, a2, dbar, m, kappa, g1, g2, E, omega, w, k1, k2,
                  k3, k4, tmp)  # fmt: skip


@njit(cache=True)
def _rk4_one(y, B, a2, dbar, m, kappa, g1, g2, E, omega, dt, n_steps, trace, split):
    """n_steps RK4 steps of one state from t = 0 (1-D y, in place); split: redo a step whose
    contact region changed at its crossing time. If trace has n_steps + 1 rows, row k gets
    (u₀, gap u₀ − x, gap rate v₀ − ẋ) after k steps."""
    n = y.size
    M = B.shape[0]
    k1, k2, k3, k4 = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    tmp, cur, y1 = np.empty(n), np.empty(n), np.empty(n)
    w = np.empty(M)
    record = trace.shape[0] == n_steps + 1
    if record:
        trace[0, 0] = y[0]
        trace[0, 1] = y[0] - y[2 * M]
        trace[0, 2] = y[M] - y[2 * M + 1]
    for step in range(n_steps):
        t = step * dt
        _step_one(t, dt, y, y1, B, a2, dbar, m, kappa, g1, g2, E, omega, w, k1, k2, k3, k4, tmp)
        if split and _region(y[0] - y[2 * M], g1, g2) != _region(y1[0] - y1[2 * M], g1, g2):
            _split_step(t, dt, y, y1, B, a2, dbar, m, kappa, g1, g2, E, omega, w, k1, k2, k3,
                        k4, tmp, cur)  # fmt: skip
        for i in range(n):
            y[i] = y1[i]
        if record:
            trace[step + 1, 0] = y[0]
            trace[step + 1, 1] = y[0] - y[2 * M]
            trace[step + 1, 2] = y[M] - y[2 * M + 1]


@njit(cache=True)
def _rk4_lanes(Y, B, a2, dbar, m, kappa, g1, g2, E, omega, dt, n_steps, split):
    """Advance the columns of Y (in place) by n_steps classical RK4 steps from t = 0: the
    vector step for all lanes, then (split) the few lanes whose contact region changed are
    redone as a scalar split step from the saved start state (the same formulas as
    _rk4_one; a lane and a single run agree to round-off)."""
    n, S = Y.shape
    M = B.shape[0]
    k1 = np.empty((n, S))
    k2 = np.empty((n, S))
    k3 = np.empty((n, S))
    k4 = np.empty((n, S))
    tmp = np.empty((n, S))
    Y0 = np.empty((n, S))
    W = np.empty((M, S))
    s1, s2, s3, s4 = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    stmp, cur, y0, y1 = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    w = np.empty(M)
    half = 0.5 * dt
    sixth = dt / 6.0
    for step in range(n_steps):
        t = step * dt
        for i in range(n):
            for s in range(S):
                Y0[i, s] = Y[i, s]
        _rhs_lanes(t, Y, B, a2, dbar, m, kappa, g1, g2, E, omega, W, k1)
        for i in range(n):
            for s in range(S):
                tmp[i, s] = Y[i, s] + half * k1[i, s]
        _rhs_lanes(t + half, tmp, B, a2, dbar, m, kappa, g1, g2, E, omega, W, k2)
        for i in range(n):
            for s in range(S):
                tmp[i, s] = Y[i, s] + half * k2[i, s]
        _rhs_lanes(t + half, tmp, B, a2, dbar, m, kappa, g1, g2, E, omega, W, k3)
        for i in range(n):
            for s in range(S):
                tmp[i, s] = Y[i, s] + dt * k3[i, s]
        _rhs_lanes(t + dt, tmp, B, a2, dbar, m, kappa, g1, g2, E, omega, W, k4)
        for i in range(n):
            for s in range(S):
                Y[i, s] += sixth * (k1[i, s] + 2.0 * (k2[i, s] + k3[i, s]) + k4[i, s])
        if split:
            for s in range(S):
                ra = _region(Y0[0, s] - Y0[2 * M, s], g1, g2)
                if ra != _region(Y[0, s] - Y[2 * M, s], g1, g2):
                    for i in range(n):
                        y0[i] = Y0[i, s]
                        y1[i] = Y[i, s]
                    _split_step(t, dt, y0, y1, B, a2, dbar, m, kappa, g1, g2, E, omega, w, s1,
                                s2, s3, s4, stmp, cur)  # fmt: skip
                    for i in range(n):
                        Y[i, s] = y1[i]


@njit(cache=True, parallel=True)
def _rk4_chunks(Y, bounds, B, a2, dbar, m, kappa, g1, g2, E, omega, dt, n_steps, split):
    """_rk4_lanes on the column blocks [bounds[c], bounds[c + 1]) of Y, one thread a block."""
    for c in prange(bounds.size - 1):
        block = np.ascontiguousarray(Y[:, bounds[c] : bounds[c + 1]])
        _rk4_lanes(block, B, a2, dbar, m, kappa, g1, g2, E, omega, dt, n_steps, split)
        Y[:, bounds[c] : bounds[c + 1]] = block


def _linear_matrix(p: dict, spring: bool) -> np.ndarray:
    """The first-order matrix of the semi-discrete system with the drive removed, the stop
    open (spring False) or acting as the spring κ(u₀ − x) (spring True)."""
    M = p["M"]
    h = 1.0 / M
    H = dense_H(M)
    n = 2 * M + 2
    A = np.zeros((n, n))
    A[:M, M : 2 * M] = np.eye(M)
    A[M : 2 * M, :M] = p["a2"] * H
    A[M : 2 * M, M : 2 * M] = p["a2"] * p["d"] * H
    A[2 * M, 2 * M + 1] = 1.0
    if spring:
        k = p["kappa"]
        A[M, 0] -= 2.0 / h * k
        A[M, 2 * M] += 2.0 / h * k
        A[2 * M + 1, 0] = k / p["m"]
        A[2 * M + 1, 2 * M] = -k / p["m"]
    return A


@functools.lru_cache(maxsize=64)
def _rk4_max_dt(key: tuple) -> float:
    p = dict(key)
    ev = np.concatenate([np.linalg.eigvals(_linear_matrix(p, s)) for s in (False, True)])

    def stable(dt):
        z = ev * dt
        return np.abs(1 + z * (1 + z / 2 * (1 + z / 3 * (1 + z / 4)))).max() <= 1.0 + 1e-12

    lo, hi = 0.0, 2.9 / np.abs(ev).max()  # the RK4 region reaches |z| ≤ 2.83 at most
    if stable(hi):
        return hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo


def rk4_max_dt(params) -> float:
    """The largest RK4 step that is linearly stable for both branches of the contact law
    (free, and the stop acting as the spring κ). The viscous term sets it: the stiffest
    mode is overdamped with rate ≈ a²·d·16·M⁴ (1.86e6 at M = 25, d = 0.001: Δt < 1.50e-6)."""
    p = make_params(params)
    return _rk4_max_dt(tuple(sorted(p.items())))


def _check_step(p: dict, dt: float) -> None:
    limit = rk4_max_dt(p)
    if dt > limit:
        raise ValueError(
            f"RK4 step {dt:.3g} exceeds its stability limit {limit:.4g} for these parameters "
            f"(the overdamped top mode of the viscous beam, rate ≈ a²·d·16·M⁴); "
            f"use at least {math.ceil(2 * math.pi / p['omega'] / limit)} steps a period"
        )


def rk4_periods(
    y0, params, n_periods: int, steps_per_period: int, *, split_events: bool = True
) -> np.ndarray:
    """Classical RK4 from drive phase 0 (t = 0) over ``n_periods`` whole drive periods
    (P = 2π/ω, Δt = P/steps_per_period). ``y0``: one state (2M + 2,) or many
    (n_states, 2M + 2), advanced together (column-wise SIMD, one thread a block).
    split_events: a step in which the gap u₀ − x enters or leaves a stop's region is redone
    in two parts at the crossing (numerics §11), so that RK4 never integrates across the kink
    of fc; without it the map's derivative (and so the multipliers) carries an error of
    order ω_c·Δt per event that does not converge smoothly in Δt.
    Returns the final state(s), same shape as y0. Refuses a step beyond RK4's stability."""
    p = make_params(params)
    M = p["M"]
    y = np.asarray(y0, dtype=float)
    single = y.ndim == 1
    Y = np.ascontiguousarray(np.atleast_2d(y).T)  # (2M + 2, n_states)
    if Y.shape[0] != 2 * M + 2:
        raise ValueError(f"a state has 2M + 2 = {2 * M + 2} numbers, got {Y.shape[0]}")
    dt = 2.0 * math.pi / p["omega"] / steps_per_period
    _check_step(p, dt)
    n_steps = int(n_periods) * int(steps_per_period)
    S = Y.shape[1]
    B = _bands(M)
    if S == 1:  # one state: the scalar kernel, the lane loops' set-up would dominate
        y1 = Y[:, 0].copy()
        _rk4_one(y1, B, p["a2"], p["a2"] * p["d"], p["m"], p["kappa"], p["g1"], p["g2"],
                 p["E"], p["omega"], dt, n_steps, np.empty((0, 3)), split_events)  # fmt: skip
        return y1 if single else y1[None, :]
    threads = max(1, min(numba.get_num_threads(), S // 8 or 1))
    per = -(-S // threads)
    bounds = np.minimum(np.arange(threads + 1) * per, S).astype(np.int64)
    _rk4_chunks(Y, bounds, B, p["a2"], p["a2"] * p["d"], p["m"], p["kappa"],
                p["g1"], p["g2"], p["E"], p["omega"], dt, n_steps, split_events)  # fmt: skip
    return Y[:, 0].copy() if single else np.ascontiguousarray(Y.T)


def rk4_trace(y0, params, n_periods: int, steps_per_period: int, *, split_events=True):
    """One state over n periods: (final state, trace (n_steps + 1, 3) of u₀, gap u₀ − x,
    gap rate v₀ − ẋ after every RK4 step, row 0 the start)."""
    p = make_params(params)
    dt = 2.0 * math.pi / p["omega"] / steps_per_period
    _check_step(p, dt)
    n_steps = int(n_periods) * int(steps_per_period)
    y = np.array(y0, dtype=float)
    trace = np.empty((n_steps + 1, 3))
    _rk4_one(y, _bands(p["M"]), p["a2"], p["a2"] * p["d"], p["m"], p["kappa"], p["g1"],
             p["g2"], p["E"], p["omega"], dt, n_steps, trace, split_events)  # fmt: skip
    return y, trace


def rest_state(params) -> np.ndarray:
    """numerics §3's initial state: the beam at rest in true coordinates (φ(0) = 0, so u = 0,
    v = 0), the slider at rest at x = 0."""
    return np.zeros(2 * make_params(params)["M"] + 2)


def _fd_steps(y: np.ndarray, p: dict, rel: float) -> np.ndarray:
    """Central-difference step per component: rel·max(|y_j|, its group's size), groups
    positions (u, x) and velocities (v, ẋ); the support's E and Eω floor the group sizes,
    so the steps stay useful at rest."""
    M = p["M"]
    pos = np.r_[y[:M], y[2 * M]]
    vel = np.r_[y[M : 2 * M], y[2 * M + 1]]
    floor = max(abs(p["E"]), 1e-8)
    scale = np.empty_like(y)
    scale[:M] = scale[2 * M] = max(np.abs(pos).max(), floor)
    scale[M : 2 * M] = scale[2 * M + 1] = max(np.abs(vel).max(), floor * p["omega"])
    return rel * np.maximum(np.abs(y), scale)


def _map_and_jacobian(y, p, n, spp, rel, split):
    """Φⁿ(y) and DΦⁿ(y) by central differences: one rk4_periods call on 2N + 1 states."""
    N = y.size
    step = _fd_steps(y, p, rel)
    states = np.empty((2 * N + 1, N))
    states[:] = y
    states[1 : N + 1] += np.diag(step)
    states[N + 1 :] -= np.diag(step)
    out = rk4_periods(states, p, n, spp, split_events=split)
    J = (out[1 : N + 1] - out[N + 1 :]).T / (2.0 * step)
    return out[0], J


def orbit_diagnostics(y, params, n_periods: int, steps_per_period: int, *, split_events=True):
    """Along the orbit from y over n periods, sampled after every RK4 step: tip amplitude
    (half peak-to-peak of u₀), contact onsets per period (a sample in contact with a stop
    after one that was not with that stop), the smallest distance of the gap s = u₀ − x to
    a stop over all free samples (min_free_distance; ≈ 0 on any impacting orbit, it is the
    approach to an impact), and the grazing indicator: the smallest distance to the stop
    being approached at the free-flight turning points of s (ṡ = v₀ − ẋ changes sign while
    free), +inf if there is none. Grazing is that distance → 0 (numerics §12)."""
    p = make_params(params)
    g1, g2 = p["g1"], p["g2"]
    final, tr = rk4_trace(y, p, n_periods, steps_per_period, split_events=split_events)
    u0, s, sd = tr[:, 0], tr[:, 1], tr[:, 2]
    state = np.where(s > g2, 1, np.where(s < -g1, -1, 0))
    onsets = int(np.count_nonzero((state[1:] != 0) & (state[1:] != state[:-1])))
    free = state == 0
    dist = np.minimum(g2 - s, s + g1)
    turn = free[1:] & free[:-1] & (sd[1:] * sd[:-1] <= 0.0)
    k = np.nonzero(turn)[0] + 1
    toward = np.where(sd[k - 1] > 0.0, g2 - s[k], s[k] + g1)  # a maximum nears the upper stop
    return {
        "tip_amplitude": 0.5 * float(u0.max() - u0.min()),
        "impacts_per_period": onsets / n_periods,
        "contact_fraction": float(np.mean(~free[1:])),
        "min_free_distance": float(dist[free].min()) if free.any() else math.inf,
        "grazing_distance": float(toward.min()) if k.size else math.inf,
        "closure": float(np.linalg.norm(final - y) / max(np.linalg.norm(y), 1e-300)),
    }


def rk4_floquet(
    params,
    y0,
    period: int,
    steps_per_period: int,
    transient_periods: int = 0,
    newton_tol: float = 1e-10,
    max_newton: int = 12,
    *,
    transient_steps_per_period: int | None = None,
    fd_rel: float = 1e-7,
    split_events: bool = True,
    diagnostics: bool = True,
) -> dict:
    """A period-n orbit of the RK4 map (n = ``period`` drive periods) and its Floquet
    multipliers. From y0 (None: rest, numerics §3) run ``transient_periods`` (at
    ``transient_steps_per_period``, default the same step), then Newton on
    F(y) = Φⁿ(y) − y with DΦⁿ by central differences (per-component steps fd_rel·max(|y_j|,
    group size)), the step from least squares on (DΦⁿ − I)δ = −F (the slider makes it nearly
    singular), halved up to 8 times when it does not reduce |F|. Stops at |F|/|y| <
    newton_tol or after max_newton Jacobians. The multipliers are the eigenvalues of DΦⁿ at
    the last iterate, sorted by decreasing modulus; lambda1 = ln|μ₁|/(nP).

    Returns a dict: fixed_point, residual (|F|/|y|), converged, iterations (Newton steps
    taken), jacobians, residual_history, multipliers, mu1 (complex), mu1_modulus,
    mu1_argument (rad), lambda1 and exponents (ln|μ|/(nP) for all μ, 1/time), period, dt,
    steps_per_period, params, seconds_transient, seconds_newton; with diagnostics also
    orbit_diagnostics' tip_amplitude, impacts_per_period, contact_fraction,
    min_free_distance, grazing_distance and closure (|Φⁿ(y) − y|/|y| of the trace run).
    split_events=False gives the plain fixed-step RK4 map: its multipliers move by 0.5 %
    between Δt 1e-6 and 5e-7 at ω 75, κ 1e5 (and by tens of per cent at coarser steps)."""
    p = make_params(params)
    M = p["M"]
    n = int(period)
    P = 2.0 * math.pi / p["omega"]
    spp = int(steps_per_period)
    y = rest_state(p) if y0 is None else np.array(y0, dtype=float)
    if y.shape != (2 * M + 2,):
        raise ValueError(f"y0 must have 2M + 2 = {2 * M + 2} numbers, got shape {y.shape}")
    clock = time.perf_counter()
    if transient_periods:
        y = rk4_periods(y, p, transient_periods, transient_steps_per_period or spp,
                        split_events=split_events)  # fmt: skip
    t_transient = time.perf_counter() - clock

    def residual(F, y):  # |F| / |y|, or / |Φⁿ(y)| where y is smaller (a start at rest)
        return float(np.linalg.norm(F) / max(np.linalg.norm(y), np.linalg.norm(F + y), 1e-300))

    phi, J = _map_and_jacobian(y, p, n, spp, fd_rel, split_events)
    F = phi - y
    res = residual(F, y)
    history = [res]
    jacobians = 1
    iterations = 0
    while res >= newton_tol and jacobians < max_newton:
        delta = np.linalg.lstsq(J - np.eye(y.size), -F, rcond=None)[0]
        trial = y + delta
        phi_t, J_t = _map_and_jacobian(trial, p, n, spp, fd_rel, split_events)
        jacobians += 1
        F_t = phi_t - trial
        halvings = 0
        while np.linalg.norm(F_t) >= np.linalg.norm(F) and halvings < 8:
            delta *= 0.5
            halvings += 1
            trial = y + delta
            F_t = rk4_periods(trial, p, n, spp, split_events=split_events) - trial
        if halvings:
            if np.linalg.norm(F_t) >= np.linalg.norm(F):
                break  # no descent along the Newton direction: stop where we are
            phi_t, J_t = _map_and_jacobian(trial, p, n, spp, fd_rel, split_events)
            jacobians += 1
            F_t = phi_t - trial
        y, F, J = trial, F_t, J_t
        res = residual(F, y)
        history.append(res)
        iterations += 1
    t_newton = time.perf_counter() - clock - t_transient
    mu = np.linalg.eigvals(J)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    out = {
        "fixed_point": y,
        "residual": res,
        "converged": res < newton_tol,
        "iterations": iterations,
        "jacobians": jacobians,
        "residual_history": history,
        "multipliers": mu,
        "mu1": complex(mu[0]),
        "mu1_modulus": float(abs(mu[0])),
        "mu1_argument": float(np.angle(mu[0])),
        "lambda1": float(np.log(abs(mu[0])) / (n * P)),
        "exponents": np.log(np.abs(mu)) / (n * P),
        "period": n,
        "dt": P / spp,
        "steps_per_period": spp,
        "params": p,
        "seconds_transient": t_transient,
        "seconds_newton": t_newton,
    }
    if diagnostics:
        out.update(orbit_diagnostics(y, p, n, spp, split_events=split_events))
    return out


def linear_leading_multiplier(params, period: int = 1) -> float:
    """g1 = g2 = 0 (the stop is the spring κ(u₀ − x) at all times, the system is linear):
    exp(λ₁·2πn/ω), λ₁ the leading real part of the first-order matrix's eigenvalues."""
    p = make_params(params)
    lam = np.linalg.eigvals(_linear_matrix(p, True)).real.max()
    return float(np.exp(lam * 2.0 * math.pi * period / p["omega"]))


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(
        prog="python -m tests.reference",
        description="Floquet multipliers of a periodic orbit of the semi-discrete ODE by RK4 "
        "and Newton on the n-period map (independent of kernels/ and sweep/).",
    )
    for name in ("omega", "E", "m", "kappa", "d", "g1", "g2", "a2"):
        ap.add_argument(f"--{name}", type=float, default=DEFAULT_PARAMS[name])
    ap.add_argument("--M", type=int, default=DEFAULT_PARAMS["M"])
    ap.add_argument("--period", type=int, default=1, help="drive periods of the orbit")
    ap.add_argument("--dt", type=float, default=1e-6, help="RK4 step (rounded to P/integer)")
    ap.add_argument("--transient", type=int, default=300, help="periods before Newton")
    ap.add_argument("--transient-dt", type=float, default=None, help="RK4 step of the transient")
    ap.add_argument("--tol", type=float, default=1e-10)
    ap.add_argument("--max-newton", type=int, default=12)
    ap.add_argument(
        "--no-split",
        action="store_true",
        help="integrate across contact onsets/releases (plain fixed-step RK4; its multipliers "
        "then carry an O(ω_c Δt) error per event)",
    )
    a = ap.parse_args(argv)
    p = make_params({k: getattr(a, k) for k in DEFAULT_PARAMS})
    P = 2.0 * math.pi / p["omega"]
    spp = max(1, round(P / a.dt))
    tspp = max(1, round(P / a.transient_dt)) if a.transient_dt else None
    r = rk4_floquet(p, None, a.period, spp, a.transient, a.tol, a.max_newton,
                    transient_steps_per_period=tspp, split_events=not a.no_split)  # fmt: skip
    print(f"dt {r['dt']:.6g} ({spp} steps a period), RK4 stability limit {rk4_max_dt(p):.4g}")
    print(f"mu1 |mu| {r['mu1_modulus']:.6f}  arg {r['mu1_argument']:+.6f} rad")
    print(f"lambda1 {r['lambda1']:.6f} /time")
    print(f"residual {r['residual']:.3e} after {r['iterations']} Newton steps "
          f"({'converged' if r['converged'] else 'NOT converged'})")  # fmt: skip
    print(f"impacts/period {r['impacts_per_period']:g}  amplitude {r['tip_amplitude']:.6f}  "
          f"grazing distance {r['grazing_distance']:.3e}")  # fmt: skip
    print("next |mu|: " + ", ".join(f"{abs(x):.4f}" for x in r["multipliers"][1:5]))
    print(f"time: transient {r['seconds_transient']:.1f} s, Newton {r['seconds_newton']:.1f} s")
    return 0 if r["converged"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
