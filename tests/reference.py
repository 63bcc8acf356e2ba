"""An independent integrator for the same semi-discrete system: classical RK4, written
from NOTES §1–3 without any code from kernels/ (GUIDE practice 7)."""

import math

import numpy as np
from numba import njit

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
