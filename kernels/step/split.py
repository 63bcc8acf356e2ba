"""A step whose gap crosses a stop, in two parts split at the crossing θΔt, each with the
HHT factors of its own length (numerics §11): the single-run loop (``kernels.point.single_run``)
and the eight-lane fix-up pass (``kernels.lanes.block_events.redo_events``) both call
:func:`split_step`, so the two kernels stay bitwise equal."""

import math

from kernels.jit import njit
from kernels.step.events import crossing_fraction, substep_factors, switch_branch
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


@njit(nogil=True, cache=True)
def monolithic_part(k, factors, u, v, a, x, xd, xa, fc, cs, sn, g_old, p2_old, z, r):
    """One monolithic step of length k.dt ending at the drive phase (cs, sn), u, v, a in
    place: a part of :func:`split_step`. Returns (x, ẋ, ẍ, fc_new, s, G_new, φ''_new,
    branch): ``branch`` as hht.solve_contact's, p its first entry."""
    _, _, phi_dd, g_new, g_w, p2_w = drive(
        k.E, k.omega, k.a2, k.dbar, k.opa, k.alpha, cs, sn, g_old, p2_old
    )
    predicted = predict(k, factors, u, v, a, x, xd, xa, fc, p2_w, g_w, False, z, r)
    s, fc_new, slide, branch = solve_contact(k, predicted, x, xd, xa, fc)
    update_beam(k, factors.w, u, v, a, z, fc_new)
    x, xd, xa = slider_step(k, x, xd, xa, fc_new, fc, slide)
    return x, xd, xa, fc_new, s, g_new, phi_dd, branch


@njit(nogil=True, cache=True)
def split_step(k, factors, u, v, a, x, xd, xa, fc, level, p, phase, tangents, work, energy):
    """The step from (u, v, a, x, ẋ, ẍ, fc), whose free-flight gap ``p`` crosses the stop
    at ``level`` (``events.crossed_stop``), in two parts split at the crossing θΔt, each
    with the HHT factors of its own length (numerics §11, ``kernels.step.events``); u, v, a and the
    ``tangents`` in place, the first part's tangent on the branch the step started on and
    its force terms switched to the new branch at the crossing (``events.switch_branch``).

    ``phase``: (cos, sin) of ωt at the step's start and end and the drive's old terms
    (G, φ'') at its start; ``work``: an ``events.SplitWork``; with ``energy``, the work of
    the support and the viscous loss of both parts. Returns (x, ẋ, ẍ, fc_new, p, s, θ,
    u_t(0) and ẋ at the crossing, support work, viscous loss): p and s those of the second
    part. ``kernels.lanes.block`` redoes its lanes' event steps with this very function."""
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
    x_start, xd_start = x, xd
    x, xd, xa, fc1, s1, g_mid, p2_mid, branch1 = monolithic_part(
        k1, f1, u, v, a, x, xd, xa, fc, cm, sm, g_old, p2_old, work.z, work.r
    )
    _, pv1, stick1, hold1 = branch1
    for j in range(n_tangents):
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
    x, xd, xa, fc_new, s2, _, p2_new, branch2 = monolithic_part(
        k2, f2, u, v, a, x, xd, xa, fc1, cs1, sn1, g_mid, p2_mid, work.z, work.r
    )
    for j in range(n_tangents):
        tangent_step(k2, f2, tangents, j, branch2, work.zt, work.rt)
    if energy:
        pairs = ((E * sm, E * sn1), (E * omega * cm, E * omega * cs1), (p2_mid, p2_new))
        dw2, dv2 = work_increments(k2, f2, work.u_old, work.v_old, u, v, pairs, scratch)
        dw += dw2
        dv += dv2 + slider_loss(k2, ((x_mid, xd_mid, s1, fc1), (x, xd, s2, fc_new)))
    return x, xd, xa, fc_new, branch2[0], s2, theta, tip_v, x_v, dw, dv
