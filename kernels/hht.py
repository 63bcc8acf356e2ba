"""The HHT-α time step of the beam–slider system (numerics §4–5), and the loop that repeats it.

Semi-discrete system (numerics §2–3), with ℍ the banded operator of ``kernels.banded``:

    u'' = a²ℍu + d̄ℍu' + f(t) − (2/h)·fc·e₀,        m x'' = fc,
    fc  = κ[(u₀ − x − g2)₊ − (x − g1 − u₀)₊],        d̄ = a²d.

HHT-α (seed (3.6)) with *every* force α-weighted (numerics §4): the new acceleration is
``a_{n+1} = (1+α)F_{n+1} − αF_n``. With the Newmark predictors

    ũ = u + Δt v + Δt²(½−β) a,    ṽ = v + Δt(1−γ) a,

the linear part gives S a_{n+1} = r − (1+α)(2/h) fc_{n+1} e₀ with the constant matrix
S = I − (1+α)(βΔt²a² + γΔt d̄)ℍ (factored once, ``kernels.banded.ul_factor``) and

    r = ℍ[(1+α)(a²ũ + d̄ṽ) − α(a²u + d̄v)] + (1+α)f_{n+1} − αf_n + α(2/h) fc_n e₀.

The bracket is a fixed combination of u, v, a, so r costs one stencil matvec. Then
ẑ = S⁻¹r, and the contact force solves one scalar equation in closed form (numerics §5).

The step is written once, as the small ``inline`` functions below: per node (the bracket,
the forcing, the Newmark updates) and per run (the drive phase, the gap predictor, the
contact solve, the slider, the statistics, the refusals). :func:`advance` calls them for one
run; ``kernels.block.step`` calls the very same functions for eight runs in lockstep, so
the two kernels agree operation for operation by construction. ``kernels.constants.prepare``
builds a run's ``Constants``, ``Factors`` and initial ``State`` (``kernels.containers``).
"""

import math

import numpy as np
from numba import njit

from kernels import status
from kernels.banded import h_matvec, ul_solve
from kernels.containers import (
    SCHEME_STAGGERED,
    State,
    Stats,
    too_deep,
)
from kernels.events import (
    crossed_stop,
    crossing_fraction,
    new_split_work,
    substep_factors,
    switch_branch,
)
from kernels.record import impact_event, linear_fraction, sample, work_increments
from kernels.tangent import renormalise

# The drive phase (cos ωt, sin ωt) is advanced by a rotation and recomputed exactly every
# PHASE_RESYNC steps, so that no step pays for sin/cos and rounding cannot accumulate.
PHASE_RESYNC = 1024


# --- the step, per node (kernels.block maps these over its lanes with lanes.lanewise) ------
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
    """a_{n+1} = ẑ − cf·fc_{n+1}·w (numerics §4–5)."""
    return z - cfc * w


@njit(nogil=True, cache=True, inline="always")
def newmark_u(u, dt, v, c1, a, bdt2, a_new):
    """u_{n+1} = u + Δt v + Δt²(½−β) a + βΔt² a_{n+1}."""
    return u + (dt * v + c1 * a + bdt2 * a_new)


@njit(nogil=True, cache=True, inline="always")
def newmark_v(v, c2, a, gdt, a_new):
    """v_{n+1} = v + Δt(1−γ) a + γΔt a_{n+1}."""
    return v + (c2 * a + gdt * a_new)


# --- the step, per run: scalars in, scalars out (kernels.block maps them over its lanes) ----
@njit(nogil=True, cache=True, inline="always")
def resyncs(n):
    """True at the steps whose drive phase is computed exactly, not rotated."""
    return n % PHASE_RESYNC == 0


@njit(nogil=True, cache=True, inline="always")
def rotate_phase(cs, sn, cos_dt, sin_dt):
    """(cos, sin) of ω(t + Δt) from those of ωt: one rotation by ωΔt."""
    return cs * cos_dt - sn * sin_dt, sn * cos_dt + cs * sin_dt


@njit(nogil=True, cache=True, inline="always")
def exact_phase(omega, n, dt):
    """(cos, sin) of ω·nΔt, evaluated directly (every PHASE_RESYNC steps)."""
    return math.cos(omega * n * dt), math.sin(omega * n * dt)


@njit(nogil=True, cache=True, inline="always")
def drive(E, omega, a2, dbar, opa, alpha, cs, sn, g_old, p2_old):
    """The support φ = E sin ωt at the new step: (φ, φ', φ'', G = a²φ + d̄φ', and the
    α-weighted G_w = (1+α)G − αG_old and Φ''_w = (1+α)φ'' − αφ''_old of the forcing)."""
    phi = E * sn
    phi_dot = E * omega * cs
    phi_dd = -E * omega * omega * sn
    g_new = a2 * phi + dbar * phi_dot
    return phi, phi_dot, phi_dd, g_new, opa * g_new - alpha * g_old, opa * phi_dd - alpha * p2_old


@njit(nogil=True, cache=True, inline="always")
def contact_row(alpha, two_h, fc):
    """α(2/h)fc_n: the −αF_n part of the tip row of r (monolithic scheme, numerics §5)."""
    return alpha * two_h * fc


@njit(nogil=True, cache=True, inline="always")
def tip_predictor(u0, v0, a0, z0, dt, c1, bdt2):
    """The tip's displacement if the new contact force were 0 (ẑ₀ its row of S⁻¹r)."""
    return u0 + dt * v0 + c1 * a0 + bdt2 * z0


@njit(nogil=True, cache=True, inline="always")
def gap_monolithic(u0_pred, x, xd, xa, fc, dt, c1, bdt2, alpha_m):
    """p of the contact equation s = p − q·fc(s) (numerics §5): the slider's own predictor and
    its α-weighted force."""
    x_pred = x + dt * xd + c1 * xa
    return u0_pred - x_pred + bdt2 * alpha_m * fc


@njit(nogil=True, cache=True, inline="always")
def gap_staggered(u0_pred, x):
    """p with the slider frozen at x_n (seed (3.7))."""
    return u0_pred - x


@njit(nogil=True, cache=True, inline="always")
def contact(p, q, inv_q_kappa, g1, g2):
    """(s, fc): the root of s = p − q·fc(s), fc(s) = κ[(s − g2)₊ − (−s − g1)₊] (numerics §5).

    Unique since fc is nondecreasing and q > 0. The force comes first, fc = (p − g)/(q +
    1/κ), then s = p − q·fc: the textbook s = (p + qκg)/(1 + qκ), fc = κ(s − g) cancels once
    qκ ≳ 1e16 (at κ = 1e25 it gave fc = 0, the stops ignored). Tends to the Signorini limit
    fc = (p − g)/q as κ → ∞. Branch-free (selects), so that it vectorises over lanes.
    """
    fc_hi = (p - g2) * inv_q_kappa
    fc_lo = (p + g1) * inv_q_kappa
    fc = fc_hi if p > g2 else (fc_lo if p < -g1 else 0.0)
    return p - q * fc, fc


@njit(nogil=True, cache=True, inline="always")
def tangent_contact(p, dp, q, inv_q_kappa, g1, g2):
    """(δs, δfc): the derivative of :func:`contact` at p applied to δp (numerics §9): on the
    branch the step took, fc = (p − g)/(q + 1/κ), so δfc = δp/(q + 1/κ); free, δfc = 0.
    The contact force is continuous in p: no saltation term."""
    dfc = dp * inv_q_kappa if (p > g2 or p < -g1) else 0.0
    return dp - q * dfc, dfc


@njit(nogil=True, cache=True, inline="always")
def finite_gap(s):
    """False once the state has left float64 (status NONFINITE)."""
    return abs(s) < 1e300


@njit(nogil=True, cache=True, inline="always")
def still_bad(bad, s):
    """1.0 once a lane's gap has been non-finite (kernels.block), else 0.0."""
    return max(bad, 0.0 if finite_gap(s) else 1.0)


@njit(nogil=True, cache=True, inline="always")
def contact_factor(cf, fc_new):
    """cf·fc_{n+1}: the factor of w in the new acceleration."""
    return cf * fc_new


@njit(nogil=True, cache=True, inline="always")
def slider_monolithic(x, xd, xa, fc_new, fc, dt, c1, c2, bdt2, gdt, opa, inv_m, alpha_m):
    """(x, ẋ, ẍ) at the new step: Newmark with the α-weighted contact force (numerics §5)."""
    xa_new = opa * fc_new * inv_m - alpha_m * fc
    return newmark_u(x, dt, xd, c1, xa, bdt2, xa_new), newmark_v(xd, c2, xa, gdt, xa_new), xa_new


@njit(nogil=True, cache=True, inline="always")
def slider_staggered(x, xprev, fc_new, inv_m, dt):
    """(x, ẋ, ẍ, x_prev) at the new step: seed (3.7)–(3.8), the central difference with
    the force from the frozen x_n."""
    xa_new = fc_new * inv_m
    x_new = 2.0 * x - xprev + dt * dt * xa_new
    return x_new, (x_new - x) / dt + 0.5 * dt * xa_new, xa_new, x


@njit(nogil=True, cache=True, inline="always")
def accumulate(
    steps,
    impacts,
    contact_steps,
    fc_pos,
    fc_neg,
    tip_lo,
    tip_hi,
    tip_sq,
    x_lo,
    x_hi,
    speed_sum,
    speed_max,
    tip,
    x,
    fc_new,
    fc,
    tip_v_old,
    x_v_old,
):  # noqa: E501
    """The fields of ``Stats`` after one more step (a contact onset: fc_new ≠ 0 after
    fc = 0), from those before and the step's tip, slider and forces; the impact velocity
    of an onset is |u_t(0) − ẋ| at the step's start, the last free state (the approach
    velocity: first order in Δt, as the onset lies within the step)."""
    touching = 1.0 if fc_new != 0.0 else 0.0
    was_free = 1.0 if fc == 0.0 else 0.0
    onset = touching * was_free
    speed = abs(tip_v_old - x_v_old)
    return (
        steps + 1.0,
        impacts + onset,
        contact_steps + touching,
        max(fc_pos, fc_new),
        max(fc_neg, -fc_new),
        min(tip_lo, tip),
        max(tip_hi, tip),
        tip_sq + tip * tip,
        min(x_lo, x),
        max(x_hi, x),
        speed_sum + onset * speed,
        max(speed_max, onset * speed),
    )


@njit(nogil=True, cache=True, inline="always")
def add_step(s, tip, x, fc_new, fc, tip_v_old, x_v_old):
    """``Stats`` ``s`` after one more step (:func:`accumulate`)."""
    r = accumulate(
        s.steps, s.impacts, s.contact_steps, s.fc_pos_max, s.fc_neg_max,
        s.tip_min, s.tip_max, s.tip_sq, s.x_min, s.x_max, s.impact_speed_sum,
        s.impact_speed_max, tip, x, fc_new, fc, tip_v_old, x_v_old,
    )  # fmt: skip
    return Stats(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9], r[10], r[11])


@njit(nogil=True, cache=True, inline="always")
def staggered_refused(dt, m, kappa):
    """The explicit slider step is unstable for Δt ≥ 2√(m/κ) (numerics §5): refused."""
    return dt >= 2.0 * math.sqrt(m / kappa)


# --- the loop ------------------------------------------------------------------------------
@njit(nogil=True, cache=True, inline="always")
def solve_free(k, factors, u, v, a, p2_w, g_w, fc, staggered, z, r):
    """z ← ẑ = S⁻¹r, r = ℍ[(1+α)(a²ũ + d̄ṽ) − α(a²u + d̄v)] + the α-weighted forcing (drive
    terms p2_w, g_w) + α(2/h)fc_n e₀ (monolithic): the acceleration if the new contact force
    were 0 (module docstring). ``r``: scratch of M."""
    M = u.shape[0]
    for i in range(M):
        z[i] = bracket(k.zu, u[i], k.zv, v[i], k.za, a[i])
    h_matvec(z, 1.0, r)
    fa, fb = factors.fa, factors.fb
    for i in range(int(k.f_lo), M):
        r[i] = add_forcing(r[i], fa[i], p2_w, fb[i], g_w)
    if not staggered:
        r[0] += contact_row(k.alpha, k.two_h, fc)
    ul_solve(factors.ul, r, z)


@njit(nogil=True, cache=True, inline="always")
def update_beam(k, w, u, v, a, z, fc_new):
    """a_{n+1} = ẑ − cf·fc·w, then the Newmark updates of u and v, node by node."""
    cfc = contact_factor(k.cf, fc_new)
    for i in range(u.shape[0]):
        an = new_acceleration(z[i], cfc, w[i])
        u[i] = newmark_u(u[i], k.dt, v[i], k.c1, a[i], k.bdt2, an)
        v[i] = newmark_v(v[i], k.c2, a[i], k.gdt, an)
        a[i] = an


@njit(nogil=True, cache=True, inline="always")
def free_gap(k, factors, u, v, a, x, xd, xa, fc, p2_w, g_w, staggered, z, r):
    """ẑ = S⁻¹r into ``z`` (:func:`solve_free`) and p of the contact equation s = p − q·fc
    (numerics §5): the gap u₀ − x at the step's end if its new contact force were 0."""
    solve_free(k, factors, u, v, a, p2_w, g_w, fc, staggered, z, r)
    u0_pred = tip_predictor(u[0], v[0], a[0], z[0], k.dt, k.c1, k.bdt2)
    if staggered:
        return gap_staggered(u0_pred, x)
    return gap_monolithic(u0_pred, x, xd, xa, fc, k.dt, k.c1, k.bdt2, k.alpha_m)


@njit(nogil=True, cache=True)
def monolithic_part(k, factors, u, v, a, x, xd, xa, fc, cs, sn, g_old, p2_old, z, r):
    """One monolithic step of length k.dt ending at the drive phase (cs, sn), u, v, a in
    place: a part of :func:`split_step`. Returns (x, ẋ, ẍ, fc_new, p, s, G_new, φ''_new)."""
    _, _, phi_dd, g_new, g_w, p2_w = drive(
        k.E, k.omega, k.a2, k.dbar, k.opa, k.alpha, cs, sn, g_old, p2_old
    )
    p = free_gap(k, factors, u, v, a, x, xd, xa, fc, p2_w, g_w, False, z, r)
    s, fc_new = contact(p, k.q, k.inv_q_kappa, k.g1, k.g2)
    update_beam(k, factors.w, u, v, a, z, fc_new)
    x, xd, xa = slider_monolithic(
        x, xd, xa, fc_new, fc, k.dt, k.c1, k.c2, k.bdt2, k.gdt, k.opa, k.inv_m, k.alpha_m
    )
    return x, xd, xa, fc_new, p, s, g_new, phi_dd


@njit(nogil=True, cache=True)
def split_step(k, factors, u, v, a, x, xd, xa, fc, level, p, phase, tangents, work, energy):
    """The step from (u, v, a, x, ẋ, ẍ, fc), whose free-flight gap ``p`` crosses the stop
    at ``level`` (``events.crossed_stop``), in two parts split at the crossing θΔt, each
    with the HHT factors of its own length (numerics §11, ``kernels.events``); u, v, a and the
    ``tangents`` in place, the first part's tangent on the branch the step started on and
    its force terms switched to the new branch at the crossing (``events.switch_branch``).

    ``phase``: (cos, sin) of ωt at the step's start and end and the drive's old terms
    (G, φ'') at its start; ``work``: an ``events.SplitWork``; with ``energy``, the work of
    the support and the viscous loss of both parts. Returns (x, ẋ, ẍ, fc_new, p, s, θ,
    u_t(0) and ẋ at the crossing, support work, viscous loss): p and s those of the second
    part. ``kernels.block`` redoes its lanes' event steps with this very function."""
    cs0, sn0, cs1, sn1, g_old, p2_old = phase
    onset = fc == 0.0
    s0 = u[0] - x
    theta = crossing_fraction(s0, (v[0] - xd) * k.dt, p, level)
    first = theta * k.dt
    n_tangents = tangents.beam.shape[0]
    scratch = (work.mid, work.hmid)
    E, omega = k.E, k.omega
    cm, sm = rotate_phase(cs0, sn0, math.cos(omega * first), math.sin(omega * first))
    # the first part, to the crossing, on the branch the step started on
    k1, f1, k2, f2 = substep_factors(k, first, factors.fa, factors.fb, work)
    if energy:
        work.u_old[:] = u
        work.v_old[:] = v
    x, xd, xa, fc1, _, _, g_mid, p2_mid = monolithic_part(
        k1, f1, u, v, a, x, xd, xa, fc, cm, sm, g_old, p2_old, work.z, work.r
    )
    for j in range(n_tangents):
        tangent_step(k1, f1, tangents, j, s0, work.zt, work.rt)
        switch_branch(k1, tangents, j, onset)
    dw = dv = 0.0
    if energy:
        pairs = ((E * sn0, E * sm), (E * omega * cs0, E * omega * cm), (p2_old, p2_mid))
        dw, dv = work_increments(k1, f1, work.u_old, work.v_old, u, v, pairs, scratch)
        work.u_old[:] = u
        work.v_old[:] = v
    tip_v, x_v = v[0], xd
    # the second part, from the crossing, on the branch its own contact solve finds
    x, xd, xa, fc_new, p2, s2, _, p2_new = monolithic_part(
        k2, f2, u, v, a, x, xd, xa, fc1, cs1, sn1, g_mid, p2_mid, work.z, work.r
    )
    for j in range(n_tangents):
        tangent_step(k2, f2, tangents, j, p2, work.zt, work.rt)
    if energy:
        pairs = ((E * sm, E * sn1), (E * omega * cm, E * omega * cs1), (p2_mid, p2_new))
        dw2, dv2 = work_increments(k2, f2, work.u_old, work.v_old, u, v, pairs, scratch)
        dw += dw2
        dv += dv2
    return x, xd, xa, fc_new, p2, s2, theta, tip_v, x_v, dw, dv


@njit(nogil=True, cache=True)
def tangent_step(k, factors, tangents, j, p, zt, rt):
    """Tangent vector j through the derivative of the step whose gap predictor was ``p``
    (numerics §9): the same functions as the step, the drive removed (its forcing added as
    zeros, so that the arithmetic is the step's), the contact by :func:`tangent_contact`.
    ``zt``, ``rt``: scratch arrays of M."""
    du, dv, da = tangents.beam[j, 0], tangents.beam[j, 1], tangents.beam[j, 2]
    sl = tangents.slider[j]
    dp = free_gap(k, factors, du, dv, da, sl[0], sl[1], sl[2], sl[3], 0.0, 0.0, False, zt, rt)
    _, dfc_new = tangent_contact(p, dp, k.q, k.inv_q_kappa, k.g1, k.g2)
    update_beam(k, factors.w, du, dv, da, zt, dfc_new)
    sl[0], sl[1], sl[2] = slider_monolithic(
        sl[0], sl[1], sl[2], dfc_new, sl[3], k.dt, k.c1, k.c2, k.bdt2, k.gdt, k.opa,
        k.inv_m, k.alpha_m,
    )  # fmt: skip
    sl[3] = dfc_new


@njit(nogil=True, cache=True)
def advance(k, factors, state, n_steps, record, stats, tangents):
    """Advance ``n_steps`` HHT steps from ``state``; every ``record.every`` steps write a
    sample row (``containers.Record``: as many as it has rows, none if it has none).

    Returns ``(state, stats, code)``: the state after the last good step (its arrays are
    ``state``'s, updated in place), the ``Stats`` accumulated onto ``stats``, and a status
    code. ``record.energy`` turns on the per-step work integrals (numerics §2). The vectors of
    ``tangents`` (``containers.Tangents``, monolithic scheme) go through the derivative of
    each step (:func:`tangent_step`) and are renormalised every ``tangents.every`` steps
    (``kernels.tangent``). A step whose gap crosses a stop (``k.split``: monolithic, contact
    resolved) is :func:`split_step`, split at the crossing (numerics §11).
    """
    u, v, a = state.u, state.v, state.a
    w = factors.w
    M = u.shape[0]
    staggered = k.scheme == SCHEME_STAGGERED
    if staggered and staggered_refused(k.dt, k.m, k.kappa):
        return state, stats, status.STAGGERED_UNSTABLE
    energy = record.energy
    events = record.events.shape[0] > 0
    splits = k.split != 0.0
    n, x, xd, xa, fc, xprev = state.n, state.x, state.xd, state.xa, state.fc, state.xprev
    cs, sn, g_old, p2_old = state.cos, state.sin, state.g_old, state.p2_old
    w_sup, w_vis = state.support_work, state.viscous_loss
    z = np.empty(M)
    r = np.empty(M)
    scratch = (np.empty(M), np.empty(M))
    u_old = np.empty(M)
    v_old = np.empty(M)
    no_row = np.empty(0)
    work = new_split_work(M)
    n_rec = record.samples.shape[0]
    rec = 0
    countdown = record.every
    phi_prev = phid_prev = phidd_prev = 0.0
    code = status.OK
    n_tangents = 0 if staggered else tangents.beam.shape[0]
    zt = np.empty(M)
    rt = np.empty(M)
    norms = np.empty(n_tangents)
    for _ in range(n_steps):
        if energy:
            phi_prev, phid_prev, phidd_prev = k.E * sn, k.E * k.omega * cs, p2_old
            u_old[:] = u
            v_old[:] = v
        cs0, sn0 = cs, sn
        n += 1
        if resyncs(n):
            cs, sn = exact_phase(k.omega, n, k.dt)
        else:
            cs, sn = rotate_phase(cs, sn, k.cos_dt, k.sin_dt)
        phi, phi_dot, phi_dd, g_new, g_w, p2_w = drive(
            k.E, k.omega, k.a2, k.dbar, k.opa, k.alpha, cs, sn, g_old, p2_old
        )

        # z ← ẑ = S⁻¹r, r the α-weighted known terms (module docstring), and the contact:
        # one scalar equation for the new gap s = u₀ − x (numerics §5)
        p = free_gap(k, factors, u, v, a, x, xd, xa, fc, p2_w, g_w, staggered, z, r)
        s, fc_new = contact(p, k.q, k.inv_q_kappa, k.g1, k.g2)
        if not finite_gap(s):
            code = status.NONFINITE
            break
        s_old = u[0] - x
        tip_v_old, x_v_old = v[0], xd  # the approach velocities of an onset (accumulate)
        level = crossed_stop(s_old, p, fc, fc_new, k.g1, k.g2) if splits else np.nan
        if level == level:  # the gap crosses a stop: the step in two parts (numerics §11)
            phase = (cs0, sn0, cs, sn, g_old, p2_old)
            x, xd, xa, fc_new, p, s, frac, tip_v_old, x_v_old, dw, dv = split_step(
                k, factors, u, v, a, x, xd, xa, fc, level, p, phase, tangents, work, energy
            )
        else:
            for j in range(n_tangents):
                tangent_step(k, factors, tangents, j, p, zt, rt)
            frac = linear_fraction(s_old, p, s, fc, fc_new, k.g1, k.g2)
            # beam: a_{n+1} = ẑ − cf·fc·w, then the Newmark updates
            update_beam(k, w, u, v, a, z, fc_new)
            if staggered:
                x, xd, xa, xprev = slider_staggered(x, xprev, fc_new, k.inv_m, k.dt)
            else:
                x, xd, xa = slider_monolithic(
                    x, xd, xa, fc_new, fc, k.dt, k.c1, k.c2, k.bdt2, k.gdt, k.opa, k.inv_m,
                    k.alpha_m,
                )  # fmt: skip
            dw = dv = 0.0
            if energy:
                drive_pairs = ((phi_prev, phi), (phid_prev, phi_dot), (phidd_prev, phi_dd))
                dw, dv = work_increments(k, factors, u_old, v_old, u, v, drive_pairs, scratch)
        if n_tangents:
            tangents.countdown[0] -= 1
            if tangents.countdown[0] == 0:
                tangents.countdown[0] = tangents.every
                renormalise(tangents, norms)
        if events and (fc_new != 0.0 or fc != 0.0):
            impact_event(
                record.events, record.event_count, (n - 1) * k.dt, k.dt, frac, fc_new, fc,
                tip_v_old, x_v_old,
            )  # fmt: skip
        stats = add_step(stats, u[0], x, fc_new, fc, tip_v_old, x_v_old)
        fc = fc_new
        g_old, p2_old = g_new, phi_dd
        w_sup += dw
        w_vis += dv

        countdown -= 1
        if countdown == 0 and rec < n_rec:
            countdown = record.every
            now = State(u, v, a, n, x, xd, xa, fc, xprev, cs, sn, g_old, p2_old, w_sup, w_vis)
            snap = record.snaps[rec] if record.snaps.shape[0] > 0 else no_row
            sample(k, factors, now, energy, record.samples[rec], snap, scratch)
            rec += 1

    state = State(u, v, a, n, x, xd, xa, fc, xprev, cs, sn, g_old, p2_old, w_sup, w_vis)
    if code == status.OK and too_deep(stats, k.kappa, k.g1, k.g2):
        code = status.DEEP_PENETRATION
    return state, stats, code
