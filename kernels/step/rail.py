"""The slider's rail and the stops' contact law, in closed form (numerics §5, §14): the
damped stops' contact solve and its tangent, the rail's damper and spring in the slider's
acceleration, and the set-valued Coulomb friction of the slider on the rail with its exact
stick. Scalar ``inline`` functions of the step (``kernels.step.hht``), mapped over the batched
kernel's lanes by ``vector.lanewise`` or called lane by lane (``kernels.lanes.contacts``)."""

import math

from kernels.jit import njit
from kernels.step.select import choose


@njit(nogil=True, cache=True, inline="always")
def rail_acceleration(x, xd, xa, dt, c1, c2, opa, alpha, c_r, k_r, inv_m):
    """The rail's damper c_r and spring k_r in the slider's new acceleration (numerics §14):
    [α(c_r ẋ + k_r x) − (1+α)(c_r ẋ̃ + k_r x̃)]/m_e, ẋ̃ and x̃ the Newmark predictors, m_e
    the effective mass of ``coefficients.with_step`` (``inv_m``). 0 without them."""
    xt_d = xd + c2 * xa
    xt = x + (dt * xd + c1 * xa)
    return (alpha * (c_r * xd + k_r * x) - opa * (c_r * xt_d + k_r * xt)) * inv_m


@njit(nogil=True, cache=True, inline="always")
def contact_branch(p, pv, q, inv_q_kappa, cs_k, g1, g2):
    """(s, fc, kink): the root fc of s = p − q·fc(s) (numerics §5) with Kelvin–Voigt stops,
    fc(s) = κ(s − g2)₊ + c_s·ṡ on the stop at g2 (and its mirror at −g1), ṡ = pv − (γ/βΔt)q·fc
    the gap's rate (numerics §14); ``cs_k`` = c_s/κ.

    Unique since fc is nondecreasing in s and ṡ and q > 0. The force comes first, fc =
    (p − g + (c_s/κ)·pv)/(q(1 + (c_s/κ)γ/(βΔt)) + 1/κ) (``inv_q_kappa``), then s = p − q·fc:
    the textbook s = (p + qκg)/(1 + qκ), fc = κ(s − g) cancels once qκ ≳ 1e16 (at κ = 1e25 it
    gave fc = 0, the stops ignored). Tends to the Signorini limit fc = (p − g)/q as κ → ∞.
    A damped stop never pulls (fc clipped at 0: the tip leaves faster than the stop
    relaxes), and where its damping would push the tip back out of it within the step, the
    tip meets the stop's face (``kink``: s = g, fc = (p − g)/q). Without damping neither
    select changes anything; ``kink`` is 1.0 there. Branch-free (selects), so that it
    vectorises over lanes.
    """
    fc_hi = ((p - g2) + cs_k * pv) * inv_q_kappa
    fc_lo = ((p + g1) + cs_k * pv) * inv_q_kappa
    upper = p > g2
    lower = p < -g1
    fc = choose(upper, fc_hi, choose(lower, fc_lo, 0.0))
    damped = cs_k > 0.0
    fc = choose(damped & ((upper & (fc < 0.0)) | (lower & (fc > 0.0))), 0.0, fc)
    s = p - q * fc
    kink = damped & (fc != 0.0) & ((upper & (s < g2)) | (lower & (s > -g1)))
    fc = choose(kink, (p - choose(upper, g2, -g1)) / choose(kink, q, 1.0), fc)
    s = choose(kink, p - q * fc, s)
    return s, fc, choose(kink, 1.0, 0.0)


@njit(nogil=True, cache=True, inline="always")
def elastic_contact(p, q, inv_q_kappa, g1, g2):
    """(s, fc) of :func:`contact_branch` without the stops' damping (c_s = 0), bitwise: its
    selects and the kink's division left out, for the batched kernel's blocks with no
    damped stop."""
    fc_hi = (p - g2) * inv_q_kappa
    fc_lo = (p + g1) * inv_q_kappa
    fc = choose(p > g2, fc_hi, choose(p < -g1, fc_lo, 0.0))
    return p - q * fc, fc


@njit(nogil=True, cache=True, inline="always")
def contact(p, pv, q, inv_q_kappa, cs_k, g1, g2):
    """(s, fc): the gap and contact force at the step's end (:func:`contact_branch`)."""
    s, fc, _ = contact_branch(p, pv, q, inv_q_kappa, cs_k, g1, g2)
    return s, fc


@njit(nogil=True, cache=True, inline="always")
def beyond_a_stop(p, g1, g2):
    """True where the gap predictor p lies beyond a stop (p > g2 or p < −g1): the step's
    contact branch, all an elastic stop's derivative depends on (:func:`tangent_contact`;
    ``kernels.step.tangent`` groups whole steps by it)."""
    return p > g2 or p < -g1


@njit(nogil=True, cache=True, inline="always")
def tangent_contact(p, pv, dp, dpv, q, inv_q_kappa, cs_k, g1, g2):
    """(δs, δfc): the derivative of :func:`contact` at (p, pv) applied to (δp, δpv)
    (numerics §9): on the branch the step took, fc = (p − g + (c_s/κ)pv)/(q' + 1/κ), so
    δfc = (δp + (c_s/κ)δpv)/(q' + 1/κ); at the stop's face δfc = δp/q; free or clipped,
    δfc = 0. The undamped contact force is continuous in p: no saltation term."""
    side = beyond_a_stop(p, g1, g2)
    if cs_k == 0.0 or not side:  # elastic stops, or free: the branch is p's side alone
        dfc = dp * inv_q_kappa if side else 0.0
        return dp - q * dfc, dfc
    _, fc, kink = contact_branch(p, pv, q, inv_q_kappa, cs_k, g1, g2)
    touching = fc != 0.0  # on a stop (``side``), damped: not clipped
    dfc = (dp + cs_k * dpv) * inv_q_kappa if touching else 0.0
    dfc = dp / q if kink != 0.0 else dfc
    return dp - q * dfc, dfc


@njit(nogil=True, cache=True, inline="always")
def stuck(stick, x_stick, x, xd, xa):
    """The slider's (x, ẋ, ẍ) after a step in which it sticks to the rail (``stick`` 1.0):
    held at ``x_stick`` at rest, exactly (numerics §14); else (x, ẋ, ẍ) unchanged."""
    held = stick != 0.0
    return choose(held, x_stick, x), choose(held, 0.0, xd), choose(held, 0.0, xa)


@njit(nogil=True, cache=True, inline="always")
def stuck_step(F_r, xd, xa):
    """1.0 if a step ends with the slider stuck to the rail: friction on and ẋ = ẍ = 0
    exactly, which rail.stuck sets and no slip ends on (numerics §14); else 0.0."""
    return choose((F_r > 0.0) & (xd == 0.0) & (xa == 0.0), 1.0, 0.0)


@njit(nogil=True, cache=True, inline="always")
def slip(f_a, f_b, theta, inv_mass, dt, rail, c_r, k_r, opa, inv_m, p, pv, bdt2, gdt):
    """What a slip with friction f_a to θΔt and f_b after it adds to the slider's step
    (numerics §14): its exact impulse and displacement (d_x, d_v), and the rail's forces
    and the contact equation's p, pv with them: (d_x, d_v, rail, p, pv)."""
    d_v = dt * (theta * f_a + (1.0 - theta) * f_b) * inv_mass
    d_x = (
        dt * dt * (f_a * (theta - 0.5 * theta * theta) + f_b * 0.5 * (1.0 - theta) ** 2) * inv_mass
    )
    shift = -opa * (c_r * d_v + k_r * d_x) * inv_m
    return d_x, d_v, rail + shift, p - d_x - bdt2 * shift, pv - d_v - gdt * shift


@njit(nogil=True, cache=True, inline="always")
def friction(F_r, k, p, pv, u0_pred, v0_pred, x, xd, xa, fc, rail):
    """Coulomb friction of limit ``F_r`` between slider and rail, set-valued (numerics §14),
    for the step of constants ``k`` from :func:`predict`'s values: returns (s, fc_new,
    slide, branch) as :func:`solve_contact`.

    The friction is not a force of the HHT step but its exact impulse and displacement,
    added to the slider's Newmark predictors (:func:`slip`): constant over a slip, so
    that a reversal or a start from rest inside a step costs no order of accuracy. A
    moving slider (ẋ ≠ 0) first slips against its motion over the whole step. If its
    velocity then reaches zero within the step (at θΔt, linearly), or it was at rest, it
    sticks at x + ½θΔt·ẋ, held there with ẋ = ẍ = 0, if the friction that holds it,
    k_r x − fc (the contact solved with the slider held: the beam's compliance ``q_b``
    alone), is within ±F_r. If not, it slips: past a reversal with the friction turned at
    θΔt, from rest against the net force."""
    inv_mass, dt, bdt2, gdt, opa, inv_m = k.inv_mass, k.dt, k.bdt2, k.gdt, k.opa, k.inv_m
    c_r, k_r, cs_k, g1, g2 = k.c_r, k.k_r, k.cs_k, k.g1, k.g2
    moving = xd != 0.0
    f_a = theta = 0.0
    if moving:  # the common case first: a slip that keeps its direction, one contact solve
        f_a = against_motion(F_r, xd)
        dx1, dv1, r1, p1, pv1 = slip(
            f_a, f_a, 0.0, inv_mass, dt, rail, c_r, k_r, opa, inv_m, p, pv, bdt2, gdt
        )
        s1, fc1 = contact(p1, pv1, k.q, k.inv_q_kappa, cs_k, g1, g2)
        v1 = slip_velocity(xd, k.c2, xa, dv1, gdt, opa, fc1, inv_m, k.alpha_m, fc, r1)
        if v1 * xd > 0.0:
            return s1, fc1, (r1, dx1, dv1, 0.0, x), (p1, pv1, 0.0, 0.0)
        theta = xd / (xd - v1)
    x_st = x + 0.5 * theta * dt * xd
    s_st, fc_st = contact(u0_pred - x_st, v0_pred, k.q_b, k.inv_qb_kappa, cs_k, g1, g2)
    f_hold = k_r * x_st - fc_st
    if abs(f_hold) <= F_r:
        slide = (rail, 0.0, 0.0, 1.0, x_st)
        return s_st, fc_st, slide, (u0_pred - x_st, v0_pred, 1.0, 0.5 * theta * dt)
    f_b = -f_a if moving else math.copysign(F_r, f_hold)
    dx2, dv2, r2, p2, pv2 = slip(
        f_a, f_b, theta, inv_mass, dt, rail, c_r, k_r, opa, inv_m, p, pv, bdt2, gdt
    )
    s2, fc2 = contact(p2, pv2, k.q, k.inv_q_kappa, cs_k, g1, g2)
    return s2, fc2, (r2, dx2, dv2, 0.0, x), (p2, pv2, 0.0, 0.0)


@njit(nogil=True, cache=True, inline="always")
def slipping(F_r, xd, tangent):
    """1.0 on a lane with friction, not a tangent lane, whose slider moves: the batched
    kernel's test for whether a block needs :func:`friction`'s slip in vector form."""
    return choose((F_r > 0.0) & (xd != 0.0) & (tangent == 0.0), 1.0, 0.0)


@njit(nogil=True, cache=True, inline="always")
def resting(F_r, xd, tangent):
    """:func:`slipping` for a slider at rest (:func:`held_at_rest`'s test starts here)."""
    return choose((F_r > 0.0) & (xd == 0.0) & (tangent == 0.0), 1.0, 0.0)


@njit(nogil=True, cache=True, inline="always")
def held_at_rest(F_r, k_r, x, xd, fc_held, tangent):
    """1.0 on a lane whose slider is at rest and stays stuck this step: :func:`friction`'s
    test, the friction that holds it, k_r x − fc (``fc_held``: the contact solved with the
    slider held), within ±F_r; so that the batched kernel takes such lanes, most of a
    sweep's with friction, in vector form."""
    rest = resting(F_r, xd, tangent) != 0.0
    return choose(rest & (abs(k_r * x - fc_held) <= F_r), 1.0, 0.0)


@njit(nogil=True, cache=True, inline="always")
def friction_lanes(F_r, held, tangent):
    """1.0 on a lane the batched kernel's friction pass takes: F_r > 0, not held at rest
    (:func:`held_at_rest`), not a tangent lane."""
    return choose((F_r > 0.0) & (held == 0.0) & (tangent == 0.0), 1.0, 0.0)


@njit(nogil=True, cache=True, inline="always")
def against_motion(F_r, xd):
    """The friction of a slip: −F_r sign ẋ (0 at rest)."""
    return -math.copysign(F_r, xd) if xd != 0.0 else 0.0


@njit(nogil=True, cache=True, inline="always")
def slip_velocity(xd, c2, xa, d_v, gdt, opa, fc_new, inv_m, alpha_m, fc, rail):
    """ẋ at the step's end of a slip (Newmark's velocity with the friction's impulse d_v)."""
    return xd + c2 * xa + d_v + gdt * (opa * fc_new * inv_m - alpha_m * fc + rail)


@njit(nogil=True, cache=True, inline="always")
def keeps_sliding(F_r, xd, v1, tangent):
    """1.0 on a lane whose slider slips on in its direction (:func:`friction`'s first case),
    its velocity at the step's end ``v1`` of the same sign as ẋ."""
    return choose((slipping(F_r, xd, tangent) != 0.0) & (v1 * xd > 0.0), 1.0, 0.0)
