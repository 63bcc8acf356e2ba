"""A run's constants, factors and initial state: what :func:`prepare` builds once (numerics §2–4).

The HHT-α matrix S = I − (1+α)(βΔt²a² + γΔt d̄)ℍ is factored here, once per run, and the
step's coefficients folded into a ``containers.Constants``; ``kernels.step.hht`` then repeats the
step with them.
"""

import numpy as np

from kernels.containers import (
    FORCING_CONSISTENT,
    FORCING_PAPER,
    SCHEME_MONOLITHIC,
    SPLIT_FLOW,
    Constants,
    Factors,
    Model,
    State,
)
from kernels.jit import njit
from kernels.step.banded import h_matvec, hht_matrix_band, ul_factor, ul_solve
from kernels.step.coefficients import matrix_coefficient, with_step
from kernels.step.events import splits_events
from kernels.step.hht import drive

# inverse iterations of first_mode: each divides the other modes by ≥ 60 (see there)
MODE_ITERATIONS = 40


@njit(nogil=True, cache=True)
def first_mode(M):
    """The first mode shape of the discrete beam, ℍφ = λ₁φ with the smallest |λ₁|, scaled
    so that its tip value φ₀ is 1 (the shape a beam started with u0, v0 takes).

    Inverse iteration with the banded UL of I − ℍ (c = 1/h⁴ on the stencil): its eigenvalues are
    1 + |λ| (ℍ is negative definite, numerics §2), so each iteration divides the second mode
    by (1 + |λ₂|)/(1 + |λ₁|) ≈ 1600/13 at M = 25, and MODE_ITERATIONS reach float64's
    rounding for any M ≥ 5. Independent of a², d and the drive.
    """
    ul = ul_factor(hht_matrix_band(M, float(M) ** 4))
    phi = np.ones(M)
    nxt = np.empty(M)
    for _ in range(MODE_ITERATIONS):
        ul_solve(ul, phi, nxt)
        tip = nxt[0]
        for i in range(M):
            phi[i] = nxt[i] / tip
    return phi


@njit(nogil=True, cache=True, inline="always")
def carried_xprev(x, xd, dt):
    """x_{n−1} rebuilt from ẋ for a state carried to another Δt (numerics §10: only the
    staggered scheme reads it)."""
    return x - dt * xd


@njit(nogil=True, cache=True)
def restart(k, state, beam, slider):
    """``state`` (a run's initial State from :func:`prepare`) with the beam (u, v, a) and
    slider (x, ẋ, ẍ, fc) of a carried state at drive phase 0 (numerics §10): they are
    physical values and are kept; the drive starts at phase 0 with this run's constants;
    x_{n−1} is rebuilt for this run's Δt. The carried arrays are copied into ``state``'s."""
    u, v, a = beam
    x, xd, xa, fc = slider
    state.u[:] = u
    state.v[:] = v
    state.a[:] = a
    return State(
        state.u, state.v, state.a, 0, x, xd, xa, fc, carried_xprev(x, xd, k.dt),
        state.cos, state.sin, state.g_old, state.p2_old, 0.0, 0.0,
    )  # fmt: skip


@njit(nogil=True, cache=True)
def resume(k, state, beam, slider, clock):
    """``state`` (from :func:`prepare`) replaced by a run's state after its step n, for a
    run that goes on with the same constants: bitwise the run it continues. ``beam`` (u, v,
    a), ``slider`` (x, ẋ, ẍ, fc), ``clock`` (n, x_{n−1}, cos ωt_n, sin ωt_n, support work,
    viscous loss). The drive's old terms are recomputed from (cos, sin) ωt_n as the step
    computes them (hht.drive)."""
    u, v, a = beam
    x, xd, xa, fc = slider
    n, xprev, cs, sn, support_work, viscous_loss = clock
    state.u[:] = u
    state.v[:] = v
    state.a[:] = a
    _, _, phi_dd, g_old, _, _ = drive(k.E, k.omega, k.a2, k.dbar, k.opa, k.alpha, cs, sn, 0.0, 0.0)
    return State(
        state.u, state.v, state.a, n, x, xd, xa, fc, xprev, cs, sn, g_old, phi_dd,
        support_work, viscous_loss,
    )  # fmt: skip


@njit(nogil=True, cache=True)
def forcing_shapes(M, forcing):
    """(fa, fb, f_lo): the support forcing added to r is fa·Φ'' + fb·G (numerics §3), from row
    f_lo on."""
    h = 1.0 / M
    h4 = h**4
    fa = np.zeros(M)
    fb = np.zeros(M)
    y = np.arange(M) * h
    if forcing == FORCING_CONSISTENT:
        # u_M = φ in the stencil: rows M−2, M−1 get (a²φ + d̄φ')(−1, +4)/h⁴ (numerics §3)
        fb[M - 2] = -1.0 / h4
        fb[M - 1] = 4.0 / h4
        f_lo = M - 2
    else:
        # seed (3.5): f̄ = −ηφ'' − η''''(a²φ + d̄φ'), η = y⁴(5 − 4y), η'''' = 120 − 480y
        for i in range(M):
            fa[i] = -(y[i] ** 4) * (5.0 - 4.0 * y[i])
            fb[i] = -(120.0 - 480.0 * y[i])
        f_lo = 0
    return fa, fb, f_lo


@njit(nogil=True, cache=True)
def prepare(model, numerics):
    """Factor S, build the constants, forcing shapes and the initial state of one run.

    ``model`` and ``numerics`` are ``containers.Model`` and ``containers.Numerics``.
    Returns ``(Constants, Factors, State)``: the forcing added to r is ``fa·Φ'' + fb·G``
    with Φ'' and G the α-weighted φ'' and a²φ + d̄φ'. At t = 0 the beam is at rest in true
    coordinates (numerics §3), or, with ``model.u0`` or ``model.v0`` ≠ 0, in the first mode
    shape (:func:`first_mode`) with tip displacement u0 and tip velocity v0.
    """
    M, dt, alpha = numerics.M, numerics.dt, numerics.alpha
    scheme, forcing = numerics.scheme, numerics.forcing
    a2, m, kappa, E, omega = model.a2, model.m, model.kappa, model.E, model.omega
    h = 1.0 / M
    h4 = h**4
    dbar = a2 * model.d
    opa = 1.0 + alpha

    ul = ul_factor(hht_matrix_band(M, matrix_coefficient(alpha, a2, dbar, h, dt)))
    e0 = np.zeros(M)
    e0[0] = 1.0
    w = np.zeros(M)
    ul_solve(ul, e0, w)  # w = S⁻¹e₀ (numerics §4): the tip's response to a unit contact force

    fa, fb, f_lo = forcing_shapes(M, forcing)

    two_h = 2.0 / h
    monolithic = scheme == SCHEME_MONOLITHIC
    split = SPLIT_FLOW if monolithic and splits_events(kappa, m, M, dt) else 0.0
    # the fields that do not depend on Δt here; those that do by coefficients.with_step
    base = Constants(
        dt=dt, c1=0.0, c2=0.0, bdt2=0.0, gdt=0.0, zu=a2 / h4, zv=0.0, za=0.0,
        alpha=alpha, opa=opa, two_h=two_h, a2=a2, dbar=dbar, E=E, omega=omega,
        kappa=kappa, g1=model.g1, g2=model.g2, inv_m=1.0 / m, alpha_m=0.0,
        q=0.0, inv_q_kappa=0.0, cf=0.0,
        cos_dt=1.0, sin_dt=0.0, scheme=float(scheme), forcing=float(forcing),
        f_lo=float(f_lo), h=h, m=m,
        split=split,
        F_r=model.F_r, c_r=model.c_r, k_r=model.k_r, c_s=model.c_s, cs_k=0.0,
        q_b=0.0, inv_qb_kappa=0.0, inv_mass=0.0,
    )  # fmt: skip
    k = with_step(base, dt, w[0], alpha)

    # initial state: u = u0·φ₁ in true coordinates (0: at rest), v = v0·φ₁; the support at
    # φ(0) = 0 moves at φ'(0) = Eω
    u = np.zeros(M)
    v = np.zeros(M)
    shaped = model.u0 != 0.0 or model.v0 != 0.0
    if shaped:
        mode = first_mode(M)
        for i in range(M):
            u[i] = model.u0 * mode[i]
            v[i] = model.v0 * mode[i]
    phi_dot0 = E * omega
    if forcing == FORCING_PAPER:
        for i in range(M):
            v[i] += fa[i] * phi_dot0  # ū_t = u_t − η φ'(0) (numerics §3, §7 erratum)
    g0 = dbar * phi_dot0  # a²φ(0) + d̄φ'(0)
    a = np.zeros(M)
    h_matvec(v, dbar / h4, a)  # a₀ = F₀ = a²ℍu₀ + d̄ℍv₀ + f(0) (the tip starts inside)
    if shaped:
        elastic = np.empty(M)
        h_matvec(u, a2 / h4, elastic)
        for i in range(M):
            a[i] += elastic[i]
    for i in range(M):
        a[i] += fb[i] * g0  # φ''(0) = 0, so fa does not enter
    x0, xdot0 = model.x0, model.xdot0
    # the slider's start acceleration is that of its rail's spring and damper (numerics
    # §14); the friction is an impulse of the step (hht.friction), not in ẍ
    rail = model.k_r * x0 + model.c_r * xdot0
    xa0 = -rail / m if rail != 0.0 else 0.0
    state = State(u, v, a, 0, x0, xdot0, xa0, 0.0, x0 - dt * xdot0, 1.0, 0.0, g0, 0.0, 0.0, 0.0)
    return k, Factors(ul, w, fa, fb), state


@njit(nogil=True, cache=True)
def point_model(point):
    """The ``Model`` of a sweep point: its parameter row (:data:`PARAM`)."""
    return Model(
        point[0], point[1], point[2], point[3], point[4], point[5],
        point[6], point[7], point[8], point[9], point[10], point[11],
        point[12], point[13], point[14], point[15],
    )  # fmt: skip
