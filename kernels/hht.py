"""The HHT-α time step of the beam–slider system (NOTES §4–5), and the loop that repeats it.

Semi-discrete system (NOTES §2–3), with ℍ the banded operator of ``kernels.banded``:

    u'' = a²ℍu + d̄ℍu' + f(t) − (2/h)·fc·e₀,        m x'' = fc,
    fc  = κ[(u₀ − x − g2)₊ − (x − g1 − u₀)₊],        d̄ = a²d.

HHT-α (seed (3.6)) with *every* force α-weighted (NOTES §4): the new acceleration is
``a_{n+1} = (1+α)F_{n+1} − αF_n``. With the Newmark predictors

    ũ = u + Δt v + Δt²(½−β) a,    ṽ = v + Δt(1−γ) a,

the linear part gives S a_{n+1} = r − (1+α)(2/h) fc_{n+1} e₀ with the constant matrix
S = I − (1+α)(βΔt²a² + γΔt d̄)ℍ (factored once, ``kernels.banded.ul_factor``) and

    r = ℍ[(1+α)(a²ũ + d̄ṽ) − α(a²u + d̄v)] + (1+α)f_{n+1} − αf_n + α(2/h) fc_n e₀.

The bracket is a fixed combination of u, v, a, so r costs one stencil matvec. Then
ẑ = S⁻¹r, and the contact force solves one scalar equation in closed form (NOTES §5).

Everything a step needs is unpacked from two flat arrays: ``k`` (constants, built once by
:func:`prepare`) and ``st`` (the scalar part of the state, carried between calls so that a
sweep can run a transient, then a recorded window, with the same state).
"""

import math

import numpy as np
from numba import njit

from kernels import status
from kernels.banded import h_matvec, hht_matrix_band, ul_factor, ul_solve

SCHEME_MONOLITHIC = 0
SCHEME_STAGGERED = 1
FORCING_CONSISTENT = 0
FORCING_PAPER = 1

# The drive phase (cos ωt, sin ωt) is advanced by a rotation and recomputed exactly every
# PHASE_RESYNC steps, so that no step pays for sin/cos and rounding cannot accumulate.
PHASE_RESYNC = 1024

# --- k: constants of one run (indices) -------------------------------------------------
K_DT, K_C1, K_C2, K_BDT2, K_GDT = 0, 1, 2, 3, 4  # Δt, Δt²(½−β), Δt(1−γ), βΔt², γΔt
K_ZU, K_ZV, K_ZA = 5, 6, 7  # bracket of r = zu·u + zv·v + za·a, with 1/h⁴ folded in
K_ALPHA, K_OPA, K_TWO_H = 8, 9, 10  # α, 1+α, 2/h
K_A2, K_DBAR, K_E, K_OMEGA = 11, 12, 13, 14
K_KAPPA, K_G1, K_G2, K_INV_M, K_ALPHA_M = 15, 16, 17, 18, 19  # …, 1/m, α/m
K_Q, K_INV_Q_KAPPA, K_CF = 20, 21, 22  # q, 1/(q + 1/κ), factor of fc in the new acceleration
K_COS_DT, K_SIN_DT = 23, 24  # rotation by ωΔt
K_SCHEME, K_FORCING, K_F_LO, K_H = 25, 26, 27, 28  # K_F_LO: first row the forcing touches
K_M_SLIDER = 29
N_K = 30

# --- st: scalar state (indices) --------------------------------------------------------
S_N, S_X, S_XD, S_XA, S_FC, S_XPREV = 0, 1, 2, 3, 4, 5  # step count, slider x, x', x'', fc
S_COS, S_SIN = 6, 7  # cos ωt_n, sin ωt_n
S_GOLD, S_P2OLD = 8, 9  # a²φ + d̄φ' and φ'' at t_n (the α-weighted support terms)
S_WSUP, S_WVIS = 10, 11  # work done by the support, energy lost to viscosity, since t = 0
N_ST = 12

# --- stats: impact statistics accumulated by advance (indices) -------------------------
T_STEPS, T_IMPACTS, T_CONTACT_STEPS = 0, 1, 2
T_FC_POS_MAX, T_FC_NEG_MAX = 3, 4  # largest fc > 0 (stop x + g2) and largest −fc (stop x − g1)
T_TIP_MIN, T_TIP_MAX, T_TIP_SQ, T_X_MIN, T_X_MAX = 5, 6, 7, 8, 9  # extremes, Σu₀², of the steps
N_STATS = 10

# --- one recorded sample (columns) -----------------------------------------------------
F_TIP, F_TIP_VEL, F_SLIDER, F_SLIDER_VEL, F_FC, F_SUPPORT = 0, 1, 2, 3, 4, 5
F_KIN, F_ELA, F_CON, F_SLK, F_WSUP, F_WVIS = 6, 7, 8, 9, 10, 11
N_FIELDS = 12


@njit(nogil=True, cache=True)
def new_stats() -> np.ndarray:
    """An empty statistics accumulator for :func:`advance` (extremes start at ∓inf)."""
    stats = np.zeros(N_STATS)
    stats[T_TIP_MIN] = stats[T_X_MIN] = np.inf
    stats[T_TIP_MAX] = stats[T_X_MAX] = -np.inf
    return stats


@njit(nogil=True, cache=True)
def max_contact_force(stats: np.ndarray) -> float:
    return max(stats[T_FC_POS_MAX], stats[T_FC_NEG_MAX])


@njit(nogil=True, cache=True)
def max_penetration(stats: np.ndarray, kappa: float) -> float:
    """Largest penetration |fc|/κ; dividing the largest force is exact: x ↦ x/κ is monotone."""
    return max_contact_force(stats) / kappa


@njit(nogil=True, cache=True)
def too_deep(stats: np.ndarray, kappa: float, g1: float, g2: float) -> bool:
    """True if a stop was penetrated by more than its own gap (status DEEP_PENETRATION)."""
    return stats[T_FC_POS_MAX] / kappa > g2 or stats[T_FC_NEG_MAX] / kappa > g1


@njit(nogil=True, cache=True)
def hht_parameters(alpha: float) -> tuple:
    """(γ, β) of the second-order HHT family for α ∈ [−⅓, 0] (seed §3.2)."""
    gamma = 0.5 - alpha
    beta = 0.25 * (1.0 - alpha) ** 2
    return gamma, beta


@njit(nogil=True, cache=True)
def prepare(M, a2, d, m, kappa, g1, g2, E, omega, x0, xdot0, alpha, dt, scheme, forcing):
    """Factor S, build the constants, forcing shapes and the initial state of one run.

    Returns ``(k, lu, w, fa, fb, st, u, v, a)``: the forcing added to r is
    ``fa·Φ'' + fb·G`` with Φ'' and G the α-weighted φ'' and a²φ + d̄φ'. Beam at rest in
    true coordinates at t = 0 (NOTES §3).
    """
    h = 1.0 / M
    h4 = h**4
    dbar = a2 * d
    gamma, beta = hht_parameters(alpha)
    c1 = dt * dt * (0.5 - beta)
    c2 = dt * (1.0 - gamma)
    opa = 1.0 + alpha

    lu = ul_factor(hht_matrix_band(M, opa * (beta * dt * dt * a2 + gamma * dt * dbar) / h4))
    e0 = np.zeros(M)
    e0[0] = 1.0
    w = np.zeros(M)
    ul_solve(lu, e0, w)  # w = S⁻¹e₀ (NOTES §4): the tip's response to a unit contact force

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

    k = np.zeros(N_K)
    k[K_DT], k[K_C1], k[K_C2], k[K_BDT2], k[K_GDT] = dt, c1, c2, beta * dt * dt, gamma * dt
    k[K_ZU] = a2 / h4
    k[K_ZV] = (opa * (a2 * dt + dbar) - alpha * dbar) / h4
    k[K_ZA] = opa * (a2 * c1 + dbar * c2) / h4
    k[K_ALPHA], k[K_OPA], k[K_TWO_H] = alpha, opa, two_h
    k[K_A2], k[K_DBAR], k[K_E], k[K_OMEGA] = a2, dbar, E, omega
    k[K_KAPPA], k[K_G1], k[K_G2] = kappa, g1, g2
    k[K_INV_M], k[K_ALPHA_M], k[K_M_SLIDER] = 1.0 / m, alpha / m, m
    # 1/(q + 1/κ), not 1/(1 + qκ): NOTES §5's stable form, exact up to κ = ∞ (solve_gap)
    k[K_Q], k[K_INV_Q_KAPPA], k[K_CF] = q, 1.0 / (q + 1.0 / kappa), cf
    k[K_COS_DT], k[K_SIN_DT] = math.cos(omega * dt), math.sin(omega * dt)
    k[K_SCHEME], k[K_FORCING], k[K_F_LO], k[K_H] = scheme, forcing, f_lo, h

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
    st = np.zeros(N_ST)
    st[S_X], st[S_XD] = x0, xdot0
    st[S_XPREV] = x0 - dt * xdot0
    st[S_COS], st[S_SIN] = 1.0, 0.0
    st[S_GOLD], st[S_P2OLD] = g0, 0.0
    return k, lu, w, fa, fb, st, u, v, a


# --- the step's per-node arithmetic, shared with kernels.block (through lanes.lanewise) ---
@njit(nogil=True, cache=True, inline="always")
def bracket(zu, u, zv, v, za, a):
    """(1+α)(a²ũ + d̄ṽ) − α(a²u + d̄v), over h⁴: the vector ℍ acts on (module docstring)."""
    return zu * u + zv * v + za * a


@njit(nogil=True, cache=True, inline="always")
def add_forcing(r, fa, p2_w, fb, g_w):
    """r plus the α-weighted support forcing fa·Φ'' + fb·G of one row (prepare)."""
    return r + (fa * p2_w + fb * g_w)


@njit(nogil=True, cache=True, inline="always")
def new_acceleration(z, cfc, w):
    """a_{n+1} = ẑ − cf·fc_{n+1}·w (NOTES §4–5)."""
    return z - cfc * w


@njit(nogil=True, cache=True, inline="always")
def newmark_u(u, dt, v, c1, a, bdt2, a_new):
    """u_{n+1} = u + Δt v + Δt²(½−β) a + βΔt² a_{n+1}."""
    return u + (dt * v + c1 * a + bdt2 * a_new)


@njit(nogil=True, cache=True, inline="always")
def newmark_v(v, c2, a, gdt, a_new):
    """v_{n+1} = v + Δt(1−γ) a + γΔt a_{n+1}."""
    return v + (c2 * a + gdt * a_new)


@njit(nogil=True, cache=True, inline="always")
def contact_force(s, kappa, g1, g2):
    """fc(s) = κ[(s − g2)₊ − (−s − g1)₊] for the gap s = u₀ − x (NOTES §1)."""
    if s > g2:
        return kappa * (s - g2)
    if s < -g1:
        return kappa * (s + g1)
    return 0.0


@njit(nogil=True, cache=True, inline="always")
def solve_gap(p, q, inv_q_kappa, g1, g2):
    """Root of s = p − q·fc(s) (NOTES §5): unique since fc is nondecreasing and q > 0.

    The force comes first, fc = (p − g2)/(q + 1/κ), then s = p − q·fc: the textbook
    s = (p + qκ·g2)/(1 + qκ), fc = κ(s − g2) cancels catastrophically once qκ ≳ 1e16 (at
    κ = 1e25 it gave fc = 0, the stops ignored). This form tends to the Signorini limit
    fc = (p − g2)/q as κ → ∞. Returns (s, fc).
    """
    if p > g2:
        fc = (p - g2) * inv_q_kappa
        return p - q * fc, fc
    if p < -g1:
        fc = (p + g1) * inv_q_kappa
        return p - q * fc, fc
    return p, 0.0


@njit(nogil=True, cache=True, inline="always")
def weight(i, h):
    """Diagonal of W = h·diag(½, 1, …, 1): half a cell at the free end (NOTES §2)."""
    return 0.5 * h if i == 0 else h


@njit(nogil=True, cache=True)
def work_increments(k, u_old, v_old, u, v, fa, fb, phi, phi_dot, phi_dd, mid, hmid):
    """Work of the support and viscous loss over one step, in the scheme's own balance.

    ``phi``, ``phi_dot``, ``phi_dd`` are (value at t_n, value at t_{n+1}) pairs. For the
    trapezoidal rule (α = 0) the discrete energy of NOTES §2 changes by exactly
    ΔH = ΔW_support − ΔW_viscous (+ the contact spring's trapezoid error), with, in the
    midpoint state ū, v̄ (the averages over the step):

    consistent, w = u − φ, r = v − φ' (relative motion):
        ΔW_support = −(Wc)ᵀ(a² w̄ Δφ + d̄ r̄ φ̄' Δt),  c = (−1, +4)/h⁴ in rows M−2, M−1,
        ΔW_viscous = −Δt d̄ r̄ᵀWℍr̄ ≥ 0;
    paper (the transformed system of seed (3.5)):
        ΔW_support = Δt f̄(t)ᵀW v̄ with f̄ averaged over the step,  ΔW_viscous = −Δt d̄ v̄ᵀWℍv̄.

    A trapezoid of the power instead would miss most of the loss of the overdamped
    modes (their decay rate d·ω² is far above 1/Δt). ``mid``, ``hmid`` are scratch (M,).
    """
    M = u.shape[0]
    h = k[K_H]
    a2 = k[K_A2]
    dbar = k[K_DBAR]
    dt = k[K_DT]
    h4 = h**4
    phid_mid = 0.5 * (phi_dot[0] + phi_dot[1])
    if k[K_FORCING] == FORCING_CONSISTENT:
        dphi = phi[1] - phi[0]
        phi_mid = 0.5 * (phi[0] + phi[1])
        shift = phid_mid
        dw = 0.0
        for i, c in ((M - 2, -1.0), (M - 1, 4.0)):
            w_mid = 0.5 * (u_old[i] + u[i]) - phi_mid
            r_mid = 0.5 * (v_old[i] + v[i]) - phid_mid
            dw -= h * c / h4 * (a2 * w_mid * dphi + dbar * r_mid * phid_mid * dt)
    else:
        shift = 0.0
        g_mid = a2 * 0.5 * (phi[0] + phi[1]) + dbar * phid_mid
        pdd_mid = 0.5 * (phi_dd[0] + phi_dd[1])
        dw = 0.0
        for i in range(M):
            dw += dt * weight(i, h) * 0.5 * (v_old[i] + v[i]) * (fa[i] * pdd_mid + fb[i] * g_mid)
    dv = 0.0
    if dbar > 0.0:
        for i in range(M):
            mid[i] = 0.5 * (v_old[i] + v[i]) - shift
        h_matvec(mid, 1.0 / h4, hmid)
        for i in range(M):
            dv -= dt * dbar * weight(i, h) * mid[i] * hmid[i]
    return dw, dv


@njit(nogil=True, cache=True)
def sample_state(k, st, u, v, a, fa, fb, energy, row, snap, rel, hrel):
    """Write one recorded sample (columns F_*) and, if ``snap`` has M+1 entries, the beam.

    Recorded displacements are true ones: u = ū + ηφ in the paper variant (η(0) = 0, so
    the tip is ū₀ either way). Energies (NOTES §2) are those whose balance the run keeps:
    kinetic ½vᵀWv, elastic −½a²wᵀWℍw, contact ½κ[(s−g2)₊² + (−s−g1)₊²] = ½fc²/κ, slider ½mẋ²;
    w = u − φ (consistent) or ū (paper). Without ``energy`` those columns are NaN.
    """
    M = u.shape[0]
    h = k[K_H]
    E = k[K_E]
    phi = E * st[S_SIN]
    paper = k[K_FORCING] == FORCING_PAPER
    x = st[S_X]
    row[F_TIP] = u[0]
    row[F_TIP_VEL] = v[0]  # η(0) = 0: the paper variant's tip velocity is v̄₀ as well
    row[F_SLIDER] = x
    row[F_SLIDER_VEL] = st[S_XD]
    row[F_FC] = st[S_FC]
    row[F_SUPPORT] = phi
    if snap.shape[0] == M + 1:
        for i in range(M):
            # fa = −η in the paper variant
            snap[i] = u[i] - fa[i] * phi if paper else u[i]
        snap[M] = phi
    if energy:
        shift = 0.0 if paper else phi
        kin = 0.0
        for i in range(M):
            # true kinetic energy uses v (consistent); the paper variant's is that of v̄
            kin += 0.5 * weight(i, h) * v[i] * v[i]
            rel[i] = u[i] - shift
        h_matvec(rel, 1.0 / h**4, hrel)
        ela = 0.0
        for i in range(M):
            ela -= 0.5 * k[K_A2] * weight(i, h) * rel[i] * hrel[i]
        # ½κ·pen² written as ½fc²/κ (pen = |fc|/κ): exact at any κ, where ½κ(s − g)² would
        # multiply the rounding of s − g by κ (κ = 1e300: 1e267 of energy from nothing)
        fc = st[S_FC]
        row[F_KIN] = kin
        row[F_ELA] = ela
        row[F_CON] = 0.5 * fc * (fc / k[K_KAPPA])
        row[F_SLK] = 0.5 * k[K_M_SLIDER] * st[S_XD] ** 2
        row[F_WSUP] = st[S_WSUP]
        row[F_WVIS] = st[S_WVIS]
    else:
        for j in range(F_KIN, N_FIELDS):
            row[j] = np.nan


@njit(nogil=True, cache=True)
def advance(k, st, u, v, a, lu, w, fa, fb, n_steps, sample_every, samples, snaps, stats, energy):
    """Advance ``n_steps`` HHT steps; after every ``sample_every`` steps write a sample.

    ``samples`` has n_steps // sample_every rows (or none: then nothing is recorded);
    ``snaps`` the same rows and M+1 columns, or zero rows. ``stats`` (T_*) accumulates
    impact statistics. Returns a status code; on a fatal one the state is left at the
    last good step. ``energy`` turns on the per-step work integrals (NOTES §2).
    """
    M = u.shape[0]
    dt, c1, c2, bdt2, gdt = k[K_DT], k[K_C1], k[K_C2], k[K_BDT2], k[K_GDT]
    zu, zv, za = k[K_ZU], k[K_ZV], k[K_ZA]
    alpha, opa, two_h = k[K_ALPHA], k[K_OPA], k[K_TWO_H]
    a2, dbar, E, omega = k[K_A2], k[K_DBAR], k[K_E], k[K_OMEGA]
    kappa, g1, g2, inv_m, alpha_m = k[K_KAPPA], k[K_G1], k[K_G2], k[K_INV_M], k[K_ALPHA_M]
    q, inv_q_kappa, cf = k[K_Q], k[K_INV_Q_KAPPA], k[K_CF]
    cos_dt, sin_dt = k[K_COS_DT], k[K_SIN_DT]
    staggered = k[K_SCHEME] == SCHEME_STAGGERED
    f_lo = int(k[K_F_LO])
    if staggered and dt >= 2.0 * math.sqrt(k[K_M_SLIDER] / kappa):
        return status.STAGGERED_UNSTABLE  # explicit slider step beyond its bound (NOTES §5)

    n = int(st[S_N])
    x, xd, xa, fc, xprev = st[S_X], st[S_XD], st[S_XA], st[S_FC], st[S_XPREV]
    cs, sn = st[S_COS], st[S_SIN]
    g_old, p2_old = st[S_GOLD], st[S_P2OLD]
    z = np.empty(M)
    r = np.empty(M)
    rel = np.empty(M)
    hrel = np.empty(M)
    u_old = np.empty(M)
    v_old = np.empty(M)
    no_row = np.empty(0)
    n_rec = samples.shape[0]
    rec = 0
    countdown = sample_every
    phi_prev = phid_prev = phidd_prev = 0.0
    n_done, impacts, contact_steps = stats[T_STEPS], stats[T_IMPACTS], stats[T_CONTACT_STEPS]
    fc_pos_max, fc_neg_max, tip_sq = stats[T_FC_POS_MAX], stats[T_FC_NEG_MAX], stats[T_TIP_SQ]
    tip_min, tip_max, x_min, x_max = (
        stats[T_TIP_MIN],
        stats[T_TIP_MAX],
        stats[T_X_MIN],
        stats[T_X_MAX],
    )
    code = status.OK
    for _ in range(n_steps):
        if energy:
            phi_prev, phid_prev, phidd_prev = E * sn, E * omega * cs, p2_old
            u_old[:] = u
            v_old[:] = v
        # drive phase at t_{n+1}: one rotation, exact resync every PHASE_RESYNC steps
        n += 1
        if n % PHASE_RESYNC == 0:
            cs, sn = math.cos(omega * n * dt), math.sin(omega * n * dt)
        else:
            cs, sn = cs * cos_dt - sn * sin_dt, sn * cos_dt + cs * sin_dt
        phi = E * sn
        phi_dot = E * omega * cs
        phi_dd = -E * omega * omega * sn
        g_new = a2 * phi + dbar * phi_dot

        # r = ℍ[(1+α)(a²ũ + d̄ṽ) − α(a²u + d̄v)] + α-weighted forcing (module docstring)
        for i in range(M):
            z[i] = bracket(zu, u[i], zv, v[i], za, a[i])
        h_matvec(z, 1.0, r)
        g_w = opa * g_new - alpha * g_old
        p2_w = opa * phi_dd - alpha * p2_old
        for i in range(f_lo, M):
            r[i] = add_forcing(r[i], fa[i], p2_w, fb[i], g_w)
        if not staggered:
            r[0] += alpha * two_h * fc  # −α·F_n holds +α(2/h)fc_n (NOTES §5)
        ul_solve(lu, r, z)  # z ← ẑ = S⁻¹r

        # contact: one scalar equation for the new gap s = u₀ − x (NOTES §5)
        u0_pred = u[0] + dt * v[0] + c1 * a[0] + bdt2 * z[0]
        if staggered:
            p = u0_pred - x
        else:
            x_pred = x + dt * xd + c1 * xa
            p = u0_pred - x_pred + bdt2 * alpha_m * fc
        s, fc_new = solve_gap(p, q, inv_q_kappa, g1, g2)
        if not (abs(s) < 1e300):
            code = status.NONFINITE
            break

        # beam: a_{n+1} = ẑ − cf·fc·w, then the Newmark updates
        cfc = cf * fc_new
        for i in range(M):
            an = new_acceleration(z[i], cfc, w[i])
            u[i] = newmark_u(u[i], dt, v[i], c1, a[i], bdt2, an)
            v[i] = newmark_v(v[i], c2, a[i], gdt, an)
            a[i] = an
        # slider
        if staggered:
            # seed (3.7)–(3.8): central difference with the force from the frozen x_n
            xa_new = fc_new * inv_m
            x_new = 2.0 * x - xprev + dt * dt * xa_new
            xd = (x_new - x) / dt + 0.5 * dt * xa_new
            xprev = x
            x = x_new
        else:
            xa_new = opa * fc_new * inv_m - alpha_m * fc
            x = newmark_u(x, dt, xd, c1, xa, bdt2, xa_new)
            xd = newmark_v(xd, c2, xa, gdt, xa_new)
        xa = xa_new

        # impact and motion statistics (locals, written back once at the end)
        n_done += 1.0
        tip = u[0]
        tip_sq += tip * tip
        tip_min = min(tip_min, tip)
        tip_max = max(tip_max, tip)
        x_min = min(x_min, x)
        x_max = max(x_max, x)
        if fc_new != 0.0:
            contact_steps += 1.0
            if fc == 0.0:
                impacts += 1.0
        fc_pos_max = max(fc_pos_max, fc_new)
        fc_neg_max = max(fc_neg_max, -fc_new)
        fc = fc_new
        g_old, p2_old = g_new, phi_dd

        if energy:
            dw, dv = work_increments(
                k,
                u_old,
                v_old,
                u,
                v,
                fa,
                fb,
                (phi_prev, phi),
                (phid_prev, phi_dot),
                (phidd_prev, phi_dd),
                rel,
                hrel,
            )
            st[S_WSUP] += dw
            st[S_WVIS] += dv

        countdown -= 1
        if countdown == 0 and rec < n_rec:
            countdown = sample_every
            st[S_N], st[S_X], st[S_XD], st[S_XA], st[S_FC] = n, x, xd, xa, fc
            st[S_COS], st[S_SIN] = cs, sn
            snap = snaps[rec] if snaps.shape[0] > 0 else no_row
            sample_state(k, st, u, v, a, fa, fb, energy, samples[rec], snap, rel, hrel)
            rec += 1

    st[S_N], st[S_X], st[S_XD], st[S_XA], st[S_FC], st[S_XPREV] = n, x, xd, xa, fc, xprev
    st[S_COS], st[S_SIN] = cs, sn
    st[S_GOLD], st[S_P2OLD] = g_old, p2_old
    stats[T_STEPS], stats[T_IMPACTS], stats[T_CONTACT_STEPS] = n_done, impacts, contact_steps
    stats[T_FC_POS_MAX], stats[T_FC_NEG_MAX], stats[T_TIP_SQ] = fc_pos_max, fc_neg_max, tip_sq
    stats[T_TIP_MIN], stats[T_TIP_MAX], stats[T_X_MIN], stats[T_X_MAX] = (
        tip_min,
        tip_max,
        x_min,
        x_max,
    )
    if code == status.OK and too_deep(stats, kappa, g1, g2):
        code = status.DEEP_PENETRATION
    return code
