"""What a scientist would otherwise run, on the same semi-discrete system (numerics §2–5).

``numpy_hht``: the HHT-α step of kernels/step/hht.py written plainly with NumPy and
``scipy.linalg.solve_banded``. ``radau``: ``scipy.integrate.solve_ivp(method="Radau")`` on
the first-order form, with its analytic (piecewise constant) Jacobian.
"""

import math

import numpy as np
import scipy.linalg
from scipy.integrate import solve_ivp

CASE = dict(M=25, a2=300.0, d=0.005, m=1.0, kappa=1e5, g1=0.1, g2=0.1, E=0.2, omega=10.0)


def operator(M):
    """Dense ℍ (with 1/h⁴) and the clamp column c of numerics §2–3."""
    h = 1.0 / M
    H = np.zeros((M, M))
    for i in range(M):
        for j, v in zip(range(i - 2, i + 3), (-1.0, 4.0, -6.0, 4.0, -1.0), strict=True):
            if 0 <= j < M:
                H[i, j] = v
    H[0, :3] = [-2.0, 4.0, -2.0]
    H[1, :4] = [2.0, -5.0, 4.0, -1.0]
    H[-1, -1] = -7.0
    c = np.zeros(M)
    c[-2], c[-1] = -1.0, 4.0
    return H / h**4, c / h**4


def gap_force(p, q, kappa, g1, g2):
    if p > g2:
        s = (p + q * kappa * g2) / (1 + q * kappa)
        return kappa * (s - g2)
    if p < -g1:
        s = (p - q * kappa * g1) / (1 + q * kappa)
        return kappa * (s + g1)
    return 0.0


def numpy_hht(
    n_steps,
    dt,
    alpha=-0.01,
    M=25,
    a2=300.0,
    d=0.005,
    m=1.0,
    kappa=1e5,
    g1=0.1,
    g2=0.1,
    E=0.2,
    omega=10.0,
):
    """Tip u(0, t_n), n = 1 … n_steps, by the monolithic HHT-α step in plain NumPy."""
    h = 1.0 / M
    H, c = operator(M)
    dbar = a2 * d
    gamma, beta = 0.5 - alpha, 0.25 * (1 - alpha) ** 2
    S = np.eye(M) - (1 + alpha) * (beta * dt**2 * a2 + gamma * dt * dbar) * H
    ab = np.zeros((5, M))
    for i in range(M):
        for j in range(max(0, i - 2), min(M, i + 3)):
            ab[2 + i - j, j] = S[i, j]
    e0 = np.zeros(M)
    e0[0] = 1.0
    w = scipy.linalg.solve_banded((2, 2), ab, e0)
    q = beta * dt**2 * (1 + alpha) * (1 / m + 2 / h * w[0])
    u, v = np.zeros(M), np.zeros(M)
    g_old = dbar * E * omega
    a = c * g_old
    x = xd = xa = fc = 0.0
    tips = np.empty(n_steps)
    for n in range(n_steps):
        t = (n + 1) * dt
        g_new = a2 * E * math.sin(omega * t) + dbar * E * omega * math.cos(omega * t)
        ut = u + dt * v + dt**2 * (0.5 - beta) * a
        vt = v + dt * (1 - gamma) * a
        r = (1 + alpha) * (a2 * H @ ut + dbar * H @ vt + c * g_new)
        r -= alpha * (a2 * H @ u + dbar * H @ v + c * g_old)
        r[0] += alpha * 2 / h * fc
        zhat = scipy.linalg.solve_banded((2, 2), ab, r)
        xt = x + dt * xd + dt**2 * (0.5 - beta) * xa
        p = ut[0] + beta * dt**2 * zhat[0] - xt + beta * dt**2 * alpha * fc / m
        fc_new = gap_force(p, q, kappa, g1, g2)
        a_new = zhat - (1 + alpha) * 2 / h * fc_new * w
        u, v = ut + beta * dt**2 * a_new, vt + gamma * dt * a_new
        xa_new = ((1 + alpha) * fc_new - alpha * fc) / m
        x, xd = xt + beta * dt**2 * xa_new, xd + dt * ((1 - gamma) * xa + gamma * xa_new)
        a, xa, fc, g_old = a_new, xa_new, fc_new, g_new
        tips[n] = u[0]
    return tips


def radau(
    T,
    rtol=1e-8,
    atol=1e-10,
    M=25,
    a2=300.0,
    d=0.005,
    m=1.0,
    kappa=1e5,
    g1=0.1,
    g2=0.1,
    E=0.2,
    omega=10.0,
):
    """Tip u(0, T) by Radau IIA (order 5) with the analytic Jacobian."""
    h = 1.0 / M
    H, c = operator(M)
    dbar = a2 * d

    def fc_of(s):
        return kappa * (max(s - g2, 0.0) - max(-s - g1, 0.0))

    def rhs(t, y):
        u, v, x, xd = y[:M], y[M : 2 * M], y[2 * M], y[2 * M + 1]
        fc = fc_of(u[0] - x)
        g = a2 * E * math.sin(omega * t) + dbar * E * omega * math.cos(omega * t)
        acc = a2 * H @ u + dbar * H @ v + c * g
        acc[0] -= 2 / h * fc
        return np.concatenate([v, acc, [xd, fc / m]])

    def jac(t, y):
        s = y[0] - y[2 * M]
        k = kappa if (s > g2 or s < -g1) else 0.0
        J = np.zeros((2 * M + 2, 2 * M + 2))
        J[:M, M : 2 * M] = np.eye(M)
        J[M : 2 * M, :M] = a2 * H
        J[M : 2 * M, M : 2 * M] = dbar * H
        J[M, 0] -= 2 / h * k
        J[M, 2 * M] += 2 / h * k
        J[2 * M, 2 * M + 1] = 1.0
        J[2 * M + 1, 0] = k / m
        J[2 * M + 1, 2 * M] = -k / m
        return J

    sol = solve_ivp(
        rhs, (0.0, T), np.zeros(2 * M + 2), method="Radau", jac=jac, rtol=rtol, atol=atol
    )
    if not sol.success:
        raise RuntimeError(sol.message)
    return sol.y[0, -1], sol.nfev
