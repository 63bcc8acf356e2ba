"""The HHT-α time step of the beam–slider system (numerics §4–5), and its tangent (§9).

Semi-discrete system (numerics §2–3), with ℍ the banded operator of ``kernels.step.banded``:

    u'' = a²ℍu + d̄ℍu' + f(t) − (2/h)·fc·e₀,        m x'' = fc,
    fc  = κ[(u₀ − x − g2)₊ − (x − g1 − u₀)₊],        d̄ = a²d.

HHT-α (seed (3.6)) with *every* force α-weighted (numerics §4): the new acceleration is
``a_{n+1} = (1+α)F_{n+1} − αF_n``. With the Newmark predictors

    ũ = u + Δt v + Δt²(½−β) a,    ṽ = v + Δt(1−γ) a,

the linear part gives S a_{n+1} = r − (1+α)(2/h) fc_{n+1} e₀ with the constant matrix
S = I − (1+α)(βΔt²a² + γΔt d̄)ℍ (factored once, ``kernels.step.banded.ul_factor``) and

    r = ℍ[(1+α)(a²ũ + d̄ṽ) − α(a²u + d̄v)] + (1+α)f_{n+1} − αf_n + α(2/h) fc_n e₀.

The bracket is a fixed combination of u, v, a, so r costs one stencil matvec. Then
ẑ = S⁻¹r, and the contact force solves one scalar equation in closed form (numerics §5).

The step is written once, as the small ``inline`` functions below: per node (the bracket,
the forcing, the Newmark updates) and per run (the drive phase, the gap predictor, the
contact solve, the slider, the statistics, the refusals), with :func:`tangent_step`, its
derivative. ``kernels.point.single_run.advance`` repeats them for one run (``kernels.step.split``
for a
step that crosses a stop); ``kernels.lanes.block.step`` calls the very same functions for eight
runs in lockstep, so the two kernels agree operation for operation by construction.
``kernels.step.constants.prepare`` builds a run's ``Constants``, ``Factors`` and initial
``State`` (``kernels.containers``).
"""

import math

from kernels.containers import Stats
from kernels.jit import njit
from kernels.step.banded import h_matvec, ul_solve
from kernels.step.rail import (  # noqa: F401 (the step's functions, re-exported for kernels.lanes.block)
    beyond_a_stop,
    contact,
    contact_branch,
    friction,
    rail_acceleration,
    slip,
    stuck,
    stuck_step,
    tangent_contact,
)

# The drive phase (cos ωt, sin ωt) is advanced by a rotation and recomputed exactly every
# PHASE_RESYNC steps, so that no step pays for sin/cos and rounding cannot accumulate.
PHASE_RESYNC = 1024


# --- the step, per node (kernels.lanes.block maps these over its lanes with lanes.lanewise) ------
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


# --- the step, per run: scalars in, scalars out (kernels.lanes.block maps them over its lanes) ----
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
def tip_rate(v0, a0, z0, c2, gdt):
    """The tip's velocity if the new contact force were 0 (the rate of tip_predictor)."""
    return v0 + c2 * a0 + gdt * z0


@njit(nogil=True, cache=True, inline="always")
def gap_monolithic(u0_pred, x, xd, xa, fc, dt, c1, bdt2, alpha_m, rail):
    """p of the contact equation s = p − q·fc(s) (numerics §5): the slider's own predictor,
    its α-weighted contact force and the rail's forces (``rail``: rail_acceleration, plus
    the friction's f/m_e, numerics §14)."""
    return gap_paper(u0_pred, x, xd, xa, fc, dt, c1, bdt2, alpha_m) - bdt2 * rail


@njit(nogil=True, cache=True, inline="always")
def gap_paper(u0_pred, x, xd, xa, fc, dt, c1, bdt2, alpha_m):
    """gap_monolithic without the rail's forces: the paper's model, which the batched
    kernel's steps without rail terms take (``block.step``); bitwise gap_monolithic at
    ``rail`` = 0 (p − 0 = p) but for the sign of an exactly zero p."""
    x_pred = x + dt * xd + c1 * xa
    return u0_pred - x_pred + bdt2 * alpha_m * fc


@njit(nogil=True, cache=True, inline="always")
def gap_rate(v0_pred, xd, xa, fc, c2, gdt, alpha_m, rail):
    """The rate of the gap at the step's end if the new contact force were 0: what the stops'
    damping c_s acts on (numerics §14); the rate of gap_monolithic."""
    return v0_pred - (xd + c2 * xa) + gdt * alpha_m * fc - gdt * rail


@njit(nogil=True, cache=True, inline="always")
def gap_staggered(u0_pred, x):
    """p with the slider frozen at x_n (seed (3.7))."""
    return u0_pred - x


@njit(nogil=True, cache=True, inline="always")
def finite_gap(s):
    """False once the state has left float64 (status NONFINITE)."""
    return abs(s) < 1e300


@njit(nogil=True, cache=True, inline="always")
def still_bad(bad, s):
    """1.0 once a lane's gap has been non-finite (kernels.lanes.block), else 0.0."""
    return max(bad, 0.0 if finite_gap(s) else 1.0)


@njit(nogil=True, cache=True, inline="always")
def contact_factor(cf, fc_new):
    """cf·fc_{n+1}: the factor of w in the new acceleration."""
    return cf * fc_new


@njit(nogil=True, cache=True, inline="always")
def slider_monolithic(x, xd, xa, fc_new, fc, dt, c1, c2, bdt2, gdt, opa, inv_m, alpha_m, rail):
    """(x, ẋ, ẍ) at the new step: Newmark with the α-weighted contact force (numerics §5)
    and the rail's forces ``rail`` (as in gap_monolithic, numerics §14)."""
    xa_new = slider_acceleration(fc_new, fc, opa, inv_m, alpha_m) + rail
    return newmark_u(x, dt, xd, c1, xa, bdt2, xa_new), newmark_v(xd, c2, xa, gdt, xa_new), xa_new


@njit(nogil=True, cache=True, inline="always")
def slider_acceleration(fc_new, fc, opa, inv_m, alpha_m):
    """The slider's new acceleration from the α-weighted contact force alone (numerics §5)."""
    return opa * fc_new * inv_m - alpha_m * fc


@njit(nogil=True, cache=True, inline="always")
def slider_paper(x, xd, xa, fc_new, fc, dt, c1, c2, bdt2, gdt, opa, inv_m, alpha_m):
    """slider_monolithic without the rail's forces (as gap_paper): bitwise the same at
    ``rail`` = 0 but for the sign of an exactly zero acceleration."""
    xa_new = slider_acceleration(fc_new, fc, opa, inv_m, alpha_m)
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
def add_step(s, tip, x, fc_new, fc, tip_v_old, x_v_old, stuck):
    """``Stats`` ``s`` after one more step (:func:`accumulate`; ``stuck``: :func:`stuck_step`
    of the step's end)."""
    r = accumulate(
        s.steps, s.impacts, s.contact_steps, s.fc_pos_max, s.fc_neg_max,
        s.tip_min, s.tip_max, s.tip_sq, s.x_min, s.x_max, s.impact_speed_sum,
        s.impact_speed_max, tip, x, fc_new, fc, tip_v_old, x_v_old,
    )  # fmt: skip
    return Stats(
        r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9], r[10], r[11],
        s.stick_steps + stuck,
    )  # fmt: skip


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
def predict(k, factors, u, v, a, x, xd, xa, fc, p2_w, g_w, staggered, z, r):
    """ẑ = S⁻¹r into ``z`` (:func:`solve_free`) and what the contact solve needs: (p, pv,
    u₀, u₀', rail): p of the contact equation s = p − q·fc (numerics §5), the gap u₀ − x
    at the step's end if its new contact force were 0, and its rate pv; the tip's own
    predictors; the rail's forces in the slider's acceleration (numerics §14)."""
    solve_free(k, factors, u, v, a, p2_w, g_w, fc, staggered, z, r)
    u0_pred = tip_predictor(u[0], v[0], a[0], z[0], k.dt, k.c1, k.bdt2)
    if staggered:
        return gap_staggered(u0_pred, x), 0.0, u0_pred, 0.0, 0.0
    v0_pred = tip_rate(v[0], a[0], z[0], k.c2, k.gdt)
    rail = rail_acceleration(x, xd, xa, k.dt, k.c1, k.c2, k.opa, k.alpha, k.c_r, k.k_r, k.inv_m)
    p = gap_monolithic(u0_pred, x, xd, xa, fc, k.dt, k.c1, k.bdt2, k.alpha_m, rail)
    pv = gap_rate(v0_pred, xd, xa, fc, k.c2, k.gdt, k.alpha_m, rail)
    return p, pv, u0_pred, v0_pred, rail


@njit(nogil=True, cache=True, inline="always")
def solve_contact(k, predicted, x, xd, xa, fc):
    """The step's contact and, with F_r > 0, its rail friction (:func:`friction`), from
    :func:`predict`'s ``predicted``: (s, fc_new, slide, branch). ``slide`` = (rail, d_x,
    d_v, stick, x_stick): the rail's forces in the slider's new acceleration, the
    friction's displacement and impulse, and 1.0 where the slider sticks, held at x_stick
    (:func:`slider_step`); ``branch`` = (p, pv, stick, hold) what :func:`tangent_step`
    follows."""
    p, pv, u0_pred, v0_pred, rail = predicted
    if k.F_r > 0.0:
        return friction(k.F_r, k, p, pv, u0_pred, v0_pred, x, xd, xa, fc, rail)
    s, fc_new = contact(p, pv, k.q, k.inv_q_kappa, k.cs_k, k.g1, k.g2)
    return s, fc_new, (rail, 0.0, 0.0, 0.0, x), (p, pv, 0.0, 0.0)


@njit(nogil=True, cache=True, inline="always")
def slider_step(k, x, xd, xa, fc_new, fc, slide):
    """(x, ẋ, ẍ) at the new step (monolithic): :func:`slider_monolithic` with the rail's
    forces, plus the friction's displacement and impulse, or held where it sticks
    (``slide`` of :func:`solve_contact`)."""
    rail, d_x, d_v, stick, x_st = slide
    x1, v1, a1 = slider_monolithic(
        x, xd, xa, fc_new, fc, k.dt, k.c1, k.c2, k.bdt2, k.gdt, k.opa, k.inv_m, k.alpha_m, rail
    )
    return stuck(stick, x_st, x1 + d_x, v1 + d_v, a1)


@njit(nogil=True, cache=True)
def tangent_step(k, factors, tangents, j, branch, zt, rt):
    """Tangent vector j through the derivative of the step whose contact ``branch`` (p, pv,
    stick, hold) :func:`solve_contact` gave (numerics §9, §14): the same functions as the
    step, the drive removed (its forcing added as zeros, so that the arithmetic is the
    step's), the contact by :func:`tangent_contact`; a stuck slider's δx held at
    δx + hold·δẋ, its δẋ = δẍ = 0, the contact then on the beam's compliance alone; the
    friction of a slip is a constant force (no δ). ``zt``, ``rt``: scratch arrays of M."""
    p, pv, stick, hold = branch
    du, dv, da = tangents.beam[j, 0], tangents.beam[j, 1], tangents.beam[j, 2]
    sl = tangents.slider[j]
    dp, dpv, du0, dv0, drail = predict(
        k, factors, du, dv, da, sl[0], sl[1], sl[2], sl[3], 0.0, 0.0, False, zt, rt
    )
    if stick != 0.0:
        dx_st = sl[0] + hold * sl[1]
        _, dfc_new = tangent_contact(
            p, pv, du0 - dx_st, dv0, k.q_b, k.inv_qb_kappa, k.cs_k, k.g1, k.g2
        )
    else:
        dx_st = sl[0]
        _, dfc_new = tangent_contact(p, pv, dp, dpv, k.q, k.inv_q_kappa, k.cs_k, k.g1, k.g2)
    update_beam(k, factors.w, du, dv, da, zt, dfc_new)
    x, xd, xa = slider_monolithic(
        sl[0], sl[1], sl[2], dfc_new, sl[3], k.dt, k.c1, k.c2, k.bdt2, k.gdt, k.opa,
        k.inv_m, k.alpha_m, drail,
    )  # fmt: skip
    sl[0], sl[1], sl[2] = stuck(stick, dx_st, x, xd, xa)
    sl[3] = dfc_new
