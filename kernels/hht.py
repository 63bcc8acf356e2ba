"""The HHT-α time step of the beam–slider system (numerics §4–5), and its tangent (§9).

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
contact solve, the slider, the statistics, the refusals), with :func:`tangent_step`, its
derivative. ``kernels.single_run.advance`` repeats them for one run (``kernels.split`` for a
step that crosses a stop); ``kernels.block.step`` calls the very same functions for eight
runs in lockstep, so the two kernels agree operation for operation by construction.
``kernels.constants.prepare`` builds a run's ``Constants``, ``Factors`` and initial
``State`` (``kernels.containers``).
"""

import math

from numba import njit

from kernels.banded import h_matvec, ul_solve
from kernels.containers import Stats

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
