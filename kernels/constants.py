"""A run's constants, factors and initial state: what :func:`prepare` builds once (NOTES §2–4).

The HHT-α matrix S = I − (1+α)(βΔt²a² + γΔt d̄)ℍ is factored here, once per run, and the
step's coefficients folded into a ``containers.Constants``; ``kernels.hht`` then repeats the
step with them.
"""

import math

import numpy as np
from numba import njit

from kernels.banded import h_matvec, hht_matrix_band, ul_factor, ul_solve
from kernels.containers import (
    FORCING_CONSISTENT,
    FORCING_PAPER,
    SCHEME_MONOLITHIC,
    Constants,
    Factors,
    State,
)


@njit(nogil=True, cache=True)
def hht_parameters(alpha: float) -> tuple:
    """(γ, β) of the second-order HHT family for α ∈ [−⅓, 0] (seed §3.2)."""
    gamma = 0.5 - alpha
    beta = 0.25 * (1.0 - alpha) ** 2
    return gamma, beta


@njit(nogil=True, cache=True)
def prepare(model, numerics):
    """Factor S, build the constants, forcing shapes and the initial state of one run.

    ``model`` and ``numerics`` are ``containers.Model`` and ``containers.Numerics``.
    Returns ``(Constants, Factors, State)``: the forcing added to r is ``fa·Φ'' + fb·G``
    with Φ'' and G the α-weighted φ'' and a²φ + d̄φ'. Beam at rest in true coordinates at
    t = 0 (NOTES §3).
    """
    M, dt, alpha = numerics.M, numerics.dt, numerics.alpha
    scheme, forcing = numerics.scheme, numerics.forcing
    a2, m, kappa, E, omega = model.a2, model.m, model.kappa, model.E, model.omega
    h = 1.0 / M
    h4 = h**4
    dbar = a2 * model.d
    gamma, beta = hht_parameters(alpha)
    c1 = dt * dt * (0.5 - beta)
    c2 = dt * (1.0 - gamma)
    opa = 1.0 + alpha

    ul = ul_factor(hht_matrix_band(M, opa * (beta * dt * dt * a2 + gamma * dt * dbar) / h4))
    e0 = np.zeros(M)
    e0[0] = 1.0
    w = np.zeros(M)
    ul_solve(ul, e0, w)  # w = S⁻¹e₀ (NOTES §4): the tip's response to a unit contact force

    fa = np.zeros(M)
    fb = np.zeros(M)
    y = np.arange(M) * h
    if forcing == FORCING_CONSISTENT:
        # u_M = φ in the stencil: rows M−2, M−1 get (a²φ + d̄φ')(−1, +4)/h⁴ (NOTES §3)
        fb[M - 2] = -1.0 / h4
        fb[M - 1] = 4.0 / h4
        f_lo = M - 2
    else:
        # seed (3.5): f̄ = −ηφ'' − η''''(a²φ + d̄φ'), η = y⁴(5 − 4y), η'''' = 120 − 480y
        for i in range(M):
            fa[i] = -(y[i] ** 4) * (5.0 - 4.0 * y[i])
            fb[i] = -(120.0 - 480.0 * y[i])
        f_lo = 0

    two_h = 2.0 / h
    if scheme == SCHEME_MONOLITHIC:
        q = beta * dt * dt * opa * (1.0 / m + two_h * w[0])
        cf = opa * two_h
    else:
        q = beta * dt * dt * two_h * w[0]  # slider frozen at x_n, contact unweighted (seed)
        cf = two_h
    k = Constants(
        dt=dt, c1=c1, c2=c2, bdt2=beta * dt * dt, gdt=gamma * dt,
        zu=a2 / h4,
        zv=(opa * (a2 * dt + dbar) - alpha * dbar) / h4,
        za=opa * (a2 * c1 + dbar * c2) / h4,
        alpha=alpha, opa=opa, two_h=two_h, a2=a2, dbar=dbar, E=E, omega=omega,
        kappa=kappa, g1=model.g1, g2=model.g2, inv_m=1.0 / m, alpha_m=alpha / m,
        # 1/(q + 1/κ), not 1/(1 + qκ): NOTES §5's stable form, exact up to κ = ∞ (contact)
        q=q, inv_q_kappa=1.0 / (q + 1.0 / kappa), cf=cf,
        cos_dt=math.cos(omega * dt), sin_dt=math.sin(omega * dt),
        scheme=float(scheme), forcing=float(forcing), f_lo=float(f_lo), h=h, m=m,
    )  # fmt: skip

    # initial state: u = 0 in true coordinates, support at φ(0) = 0 moving at φ'(0) = Eω
    u = np.zeros(M)
    v = np.zeros(M)
    phi_dot0 = E * omega
    if forcing == FORCING_PAPER:
        for i in range(M):
            v[i] = fa[i] * phi_dot0  # ū_t = −η φ'(0) (NOTES §3, §7 erratum)
    g0 = dbar * phi_dot0  # a²φ(0) + d̄φ'(0)
    a = np.zeros(M)
    h_matvec(v, dbar / h4, a)  # a₀ = F₀ = d̄ℍv₀ + f(0) (no contact: the tip starts inside)
    for i in range(M):
        a[i] += fb[i] * g0  # φ''(0) = 0, so fa does not enter
    x0, xdot0 = model.x0, model.xdot0
    state = State(u, v, a, 0, x0, xdot0, 0.0, 0.0, x0 - dt * xdot0, 1.0, 0.0, g0, 0.0, 0.0, 0.0)
    return k, Factors(ul, w, fa, fb), state
