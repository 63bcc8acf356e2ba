"""A step whose gap crosses a stop, in two parts split at the crossing θΔt, each with the
HHT factors of its own length (numerics §11): the single-run loop (``kernels.point.single_run``)
and the eight-lane fix-up pass (``kernels.lanes.block_events.redo_events``) both call
:func:`split_step`, so the two kernels stay bitwise equal.

Two tangents (``Constants.split``, numerics §11 and §13):

- SPLIT_FLOW, the flow's derivative (Lyapunov exponents): the first part's tangent on the
  branch the step started on, its force terms switched to the new branch at the crossing
  (``events.switch_branch``);
- SPLIT_MAP, the derivative of the discrete map itself (Newton on periodic orbits): each
  part on its branch, forced (the first on the start's, the second on the end's, so that
  the map is smooth in the state while the crossing stays in the step), plus the
  dependence on the state of θ itself: δθ from ``events.crossing_gradient`` of the gap's
  start, rate and free-flight end (the whole step's ``predict`` on the tangent), times the
  derivative of the step's end state in θ, a central difference of two more splits at
  θ ± THETA_STEP. With the trapezoidal member of the family (α = 0, which the orbit's map
  takes) a part of length 0 is the identity and one of length Δt the whole step, so this
  map is continuous where the crossing moves across a step's end (numerics §13).
  Elastic stops without the rail's friction only: a damped stop's force jumps at onset and
  a sticking slider is a mode of its own (numerics §14), where the map is not smooth and
  the flow's tangent is taken.
"""

import math

from kernels.containers import SPLIT_MAP
from kernels.jit import njit
from kernels.step.events import (
    crossing_gradient,
    crossing_root,
    substep_factors,
    switch_branch,
)
from kernels.step.hht import (
    drive,
    predict,
    rotate_phase,
    slider_step,
    solve_contact,
    tangent_step,
    update_beam,
)
from kernels.step.record import slider_loss, work_increments

# the step in θ of the central difference that gives the end state's derivative in θ: the
# end state moves with θ by about Δt times the jump of its rate (small, the force being
# continuous), so rounding (1e-16 of the state over 2e-5) and truncation (θ's cube) both stay
# far below Newton's tolerance
THETA_STEP = 1e-5
# a part forced on no branch: it solves its own contact (the flow's tangent)
UNFORCED = math.nan


@njit(nogil=True, cache=True, inline="always")
def forced_contact(k, predicted, x, side):
    """(s, fc, slide, branch) of a part forced on the stop ``side`` (+1 the stop at g2, −1
    the one at −g1, 0 free) whatever its gap (elastic stops, no friction): the linear
    branch's force fc = (p − g)/(q + 1/κ) (numerics §5), and for the tangent a gap p on
    that side (``hht.tangent_contact`` reads the branch from p's side alone)."""
    p, pv, _, _, rail = predicted
    if side > 0.0:
        fc, rep = (p - k.g2) * k.inv_q_kappa, k.g2 + 1.0
    elif side < 0.0:
        fc, rep = (p + k.g1) * k.inv_q_kappa, -k.g1 - 1.0
    else:
        fc, rep = 0.0, 0.5 * (k.g2 - k.g1)
    return p - k.q * fc, fc, (rail, 0.0, 0.0, 0.0, x), (rep, pv, 0.0, 0.0)


@njit(nogil=True, cache=True)
def monolithic_part(k, factors, u, v, a, x, xd, xa, fc, cs, sn, g_old, p2_old, z, r, side):
    """One monolithic step of length k.dt ending at the drive phase (cs, sn), u, v, a in
    place: a part of :func:`split_step`, its contact solved (``side`` UNFORCED) or forced on
    ``side`` (:func:`forced_contact`). Returns (x, ẋ, ẍ, fc_new, s, G_new, φ''_new, branch,
    p): ``branch`` what hht.tangent_step follows, p the contact equation's (the friction's,
    where it moved it)."""
    _, _, phi_dd, g_new, g_w, p2_w = drive(
        k.E, k.omega, k.a2, k.dbar, k.opa, k.alpha, cs, sn, g_old, p2_old
    )
    predicted = predict(k, factors, u, v, a, x, xd, xa, fc, p2_w, g_w, False, z, r)
    if side == side:
        s, fc_new, slide, branch = forced_contact(k, predicted, x, side)
        p = predicted[0]
    else:
        s, fc_new, slide, branch = solve_contact(k, predicted, x, xd, xa, fc)
        p = branch[0]
    update_beam(k, factors.w, u, v, a, z, fc_new)
    x, xd, xa = slider_step(k, x, xd, xa, fc_new, fc, slide)
    return x, xd, xa, fc_new, s, g_new, phi_dd, branch, p


@njit(nogil=True, cache=True)
def two_parts(k, factors, u, v, a, x, xd, xa, fc, theta, phase, sides, tangents, n_tangents, work,
              energy):  # fmt: skip
    """The two parts of :func:`split_step` split at θ, u, v, a and the first ``n_tangents``
    of ``tangents`` in place: each part's contact forced on ``sides`` (or solved, UNFORCED)
    and the tangents through the map's parts (forced), or the flow's (unforced: the first
    part's tangent on the branch the step started on, switched at the crossing). Returns
    (x, ẋ, ẍ, fc_new, p, s, u_t(0) and ẋ at the crossing, support work, viscous loss)."""
    cs0, sn0, cs1, sn1, g_old, p2_old = phase
    onset = fc == 0.0
    s0 = u[0] - x
    first = theta * k.dt
    scratch = (work.mid, work.hmid)
    E, omega = k.E, k.omega
    mapped = sides[0] == sides[0]
    cm, sm = rotate_phase(cs0, sn0, math.cos(omega * first), math.sin(omega * first))
    # the first part, to the crossing, on the branch the step started on
    k1, f1, k2, f2 = substep_factors(k, first, factors.fa, factors.fb, work)
    if energy:
        work.u_old[:] = u
        work.v_old[:] = v
    x_start, xd_start = x, xd
    x, xd, xa, fc1, s1, g_mid, p2_mid, branch1, _ = monolithic_part(
        k1, f1, u, v, a, x, xd, xa, fc, cm, sm, g_old, p2_old, work.z, work.r, sides[0]
    )
    _, pv1, stick1, hold1 = branch1
    for j in range(n_tangents):
        if mapped:
            tangent_step(k1, f1, tangents, j, branch1, work.zt, work.rt)
        else:
            tangent_step(k1, f1, tangents, j, (s0, pv1, stick1, hold1), work.zt, work.rt)
            switch_branch(k1, tangents, j, onset)
    dw = dv = 0.0
    if energy:
        pairs = ((E * sn0, E * sm), (E * omega * cs0, E * omega * cm), (p2_old, p2_mid))
        dw, dv = work_increments(k1, f1, work.u_old, work.v_old, u, v, pairs, scratch)
        dv += slider_loss(k1, ((x_start, xd_start, s0, fc), (x, xd, s1, fc1)))
        work.u_old[:] = u
        work.v_old[:] = v
    tip_v, x_v = v[0], xd
    x_mid, xd_mid = x, xd
    # the second part, from the crossing, on the branch its own contact solve finds
    x, xd, xa, fc_new, s2, _, p2_new, branch2, p2 = monolithic_part(
        k2, f2, u, v, a, x, xd, xa, fc1, cs1, sn1, g_mid, p2_mid, work.z, work.r, sides[1]
    )
    for j in range(n_tangents):
        tangent_step(k2, f2, tangents, j, branch2, work.zt, work.rt)
    if energy:
        pairs = ((E * sm, E * sn1), (E * omega * cm, E * omega * cs1), (p2_mid, p2_new))
        dw2, dv2 = work_increments(k2, f2, work.u_old, work.v_old, u, v, pairs, scratch)
        dw += dw2
        dv += dv2 + slider_loss(k2, ((x_mid, xd_mid, s1, fc1), (x, xd, s2, fc_new)))
    return x, xd, xa, fc_new, p2, s2, tip_v, x_v, dw, dv


@njit(nogil=True, cache=True)
def split_step(k, factors, u, v, a, x, xd, xa, fc, level, p, phase, tangents, work, energy):
    """The step from (u, v, a, x, ẋ, ẍ, fc), whose free-flight gap ``p`` crosses the stop
    at ``level`` (``events.crossed_stop``), in two parts split at the crossing θΔt, each
    with the HHT factors of its own length (numerics §11, ``kernels.step.events``); u, v, a and the
    ``tangents`` in place, through the flow's derivative or the map's (module docstring).

    ``phase``: (cos, sin) of ωt at the step's start and end and the drive's old terms
    (G, φ'') at its start; ``work``: an ``events.SplitWork``; with ``energy``, the work of
    the support and the viscous loss of both parts. Returns (x, ẋ, ẍ, fc_new, p, s, θ,
    u_t(0) and ẋ at the crossing, support work, viscous loss): p and s those of the second
    part. ``kernels.lanes.block`` redoes its lanes' event steps with this very function."""
    s0 = u[0] - x
    slope = (v[0] - xd) * k.dt
    theta, quadratic = crossing_root(s0, slope, p, level)
    n_tangents = tangents.beam.shape[0]
    mapped = k.split == SPLIT_MAP and k.c_s == 0.0 and k.F_r == 0.0
    sides = (UNFORCED, UNFORCED)
    if mapped:  # the map's own (module docstring): the parts forced on their branches
        stop = 1.0 if level == k.g2 else -1.0
        sides = (0.0, stop) if fc == 0.0 else (1.0 if fc > 0.0 else -1.0, 0.0)
    if not mapped or n_tangents == 0:  # no δθ to carry: the parts alone
        out = two_parts(
            k, factors, u, v, a, x, xd, xa, fc, theta, phase, sides, tangents, n_tangents,
            work, energy,
        )  # fmt: skip
        return out[0], out[1], out[2], out[3], out[4], out[5], theta, out[6], out[7], out[8], out[9]
    g0, g_slope, g_end = crossing_gradient(s0, slope, p, level, theta, quadratic)
    for j in range(n_tangents):  # δθ of each tangent vector, before the step moves them
        du, dv = tangents.beam[j, 0], tangents.beam[j, 1]
        sl = tangents.slider[j]
        dp = predict(
            k, factors, du, dv, tangents.beam[j, 2], sl[0], sl[1], sl[2], sl[3], 0.0, 0.0,
            False, work.zt, work.rt,
        )[0]  # fmt: skip
        work.dtheta[j] = g0 * (du[0] - sl[0]) + g_slope * (dv[0] - sl[1]) * k.dt + g_end * dp
    work.u_start[:] = u
    work.v_start[:] = v
    work.a_start[:] = a
    lo, hi = max(theta - THETA_STEP, 0.0), min(theta + THETA_STEP, 1.0)
    # no vectors and no energy, typed as the other calls' int64 and bool (literals 0 and
    # False would make Numba compile two_parts a second time, some 6 s of a cold compile)
    no, off = n_tangents * 0, energy and not energy
    up = two_parts(k, factors, u, v, a, x, xd, xa, fc, hi, phase, sides, tangents, no, work, off)
    work.u_theta[:] = u
    work.v_theta[:] = v
    work.a_theta[:] = a
    _restore(work, u, v, a)
    down = two_parts(k, factors, u, v, a, x, xd, xa, fc, lo, phase, sides, tangents, no, work, off)
    width = hi - lo
    for i in range(u.shape[0]):
        work.u_theta[i] = (work.u_theta[i] - u[i]) / width
        work.v_theta[i] = (work.v_theta[i] - v[i]) / width
        work.a_theta[i] = (work.a_theta[i] - a[i]) / width
    slider_theta = (
        (up[0] - down[0]) / width, (up[1] - down[1]) / width, (up[2] - down[2]) / width,
        (up[3] - down[3]) / width,
    )  # fmt: skip
    _restore(work, u, v, a)
    out = two_parts(
        k, factors, u, v, a, x, xd, xa, fc, theta, phase, sides, tangents, n_tangents, work,
        energy,
    )  # fmt: skip
    for j in range(n_tangents):
        dth = work.dtheta[j]
        beam, sl = tangents.beam[j], tangents.slider[j]
        for i in range(u.shape[0]):
            beam[0, i] += work.u_theta[i] * dth
            beam[1, i] += work.v_theta[i] * dth
            beam[2, i] += work.a_theta[i] * dth
        for c in range(4):
            sl[c] += slider_theta[c] * dth
    return out[0], out[1], out[2], out[3], out[4], out[5], theta, out[6], out[7], out[8], out[9]


@njit(nogil=True, cache=True, inline="always")
def _restore(work, u, v, a):
    u[:] = work.u_start
    v[:] = work.v_start
    a[:] = work.a_start
