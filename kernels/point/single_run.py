"""One run's loop (numerics §4–5, §11): :func:`advance` repeats the HHT step of
``kernels.step.hht`` ``n_steps`` times, splitting at a stop's crossing (``kernels.step.split``),
carrying the tangent vectors and recording samples and impacts. ``kernels.lanes.block.step`` is
its loop body for eight runs in lockstep."""

import numpy as np

from kernels import status
from kernels.containers import SCHEME_STAGGERED, State
from kernels.jit import njit
from kernels.step import (
    add_step,
    apply_run,
    beyond_a_stop,
    crossed_stop,
    defer_step,
    drive,
    exact_phase,
    finite_gap,
    impact_event,
    linear_fraction,
    new_split_work,
    predict,
    renormalise,
    resyncs,
    rotate_phase,
    sample,
    slider_loss,
    slider_staggered,
    slider_step,
    solve_contact,
    split_step,
    staggered_refused,
    stick_event,
    stuck_step,
    tangent_step,
    too_deep,
    update_beam,
    work_increments,
)


@njit(nogil=True, cache=True)
def advance(k, factors, state, n_steps, record, stats, tangents):
    """Advance ``n_steps`` HHT steps from ``state``; every ``record.every`` steps write a
    sample row (``containers.Record``: as many as it has rows, none if it has none).

    Returns ``(state, stats, code)``: the state after the last good step (its arrays are
    ``state``'s, updated in place), the ``Stats`` accumulated onto ``stats``, and a status
    code. ``record.energy`` turns on the per-step work integrals (numerics §2). The vectors of
    ``tangents`` (``containers.Tangents``, monolithic scheme) go through the derivative of
    each step (:func:`tangent_step`; given ``tangents.powers``, each run of whole steps on
    one side at once, ``kernels.step.tangent``) and are renormalised every ``tangents.every`` steps
    (``kernels.step.tangent``). A step whose gap crosses a stop (``k.split``: monolithic, contact
    resolved) is :func:`split_step`, split at the crossing (numerics §11).
    """
    # One of the functions over 80 lines, on purpose: it is the single-run loop,
    # carrying 15 scalars of the state from step to step; its phase, slider, renormalisation
    # and sample pieces moved into inline functions cost a large share of its speed
    # (benchmarks/test_bench_single_run.py measures it).
    u, v, a = state.u, state.v, state.a
    w = factors.w
    M = u.shape[0]
    staggered = k.scheme == SCHEME_STAGGERED
    if staggered and staggered_refused(k.dt, k.m, k.kappa):
        return state, stats, status.STAGGERED_UNSTABLE
    energy = record.energy
    events = record.events.shape[0] > 0
    sticks = record.sticks.shape[0] > 0 and k.F_r > 0.0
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
    # whole steps' tangents by runs (kernels.step.tangent, numerics §13): where the map
    # gave A's powers, and where a step's derivative is A on its side (elastic, no friction)
    runs = n_tangents > 0 and tangents.powers.shape[0] > 0 and k.cs_k == 0.0 and k.F_r == 0.0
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
        # one scalar equation for the new gap s = u₀ − x (numerics §5), with the rail's
        # friction (numerics §14)
        predicted = predict(k, factors, u, v, a, x, xd, xa, fc, p2_w, g_w, staggered, z, r)
        s, fc_new, slide, branch = solve_contact(k, predicted, x, xd, xa, fc)
        p = branch[0]
        if not finite_gap(s):
            code = status.NONFINITE
            break
        s_old = u[0] - x
        tip_v_old, x_v_old = v[0], xd  # the approach velocities of an onset (accumulate)
        x_start, xd_start = x, xd  # split_step returns x_v_old at the crossing
        level = crossed_stop(s_old, p, fc, fc_new, k.g1, k.g2) if splits else np.nan
        if level == level:  # the gap crosses a stop: the step in two parts (numerics §11)
            if runs:
                apply_run(tangents)
            phase = (cs0, sn0, cs, sn, g_old, p2_old)
            x, xd, xa, fc_new, p, s, frac, tip_v_old, x_v_old, dw, dv = split_step(
                k, factors, u, v, a, x, xd, xa, fc, level, p, phase, tangents, work, energy
            )
        else:
            if runs:
                defer_step(tangents, beyond_a_stop(p, k.g1, k.g2))
            else:
                for j in range(n_tangents):
                    tangent_step(k, factors, tangents, j, branch, zt, rt)
            frac = linear_fraction(s_old, p, s, fc, fc_new, k.g1, k.g2)
            # beam: a_{n+1} = ẑ − cf·fc·w, then the Newmark updates
            update_beam(k, w, u, v, a, z, fc_new)
            x_old, xd_old = x, xd
            if staggered:
                x, xd, xa, xprev = slider_staggered(x, xprev, fc_new, k.inv_m, k.dt)
            else:
                x, xd, xa = slider_step(k, x, xd, xa, fc_new, fc, slide)
            dw = dv = 0.0
            if energy:
                drive_pairs = ((phi_prev, phi), (phid_prev, phi_dot), (phidd_prev, phi_dd))
                dw, dv = work_increments(k, factors, u_old, v_old, u, v, drive_pairs, scratch)
                ends = ((x_old, xd_old, s_old, fc), (x, xd, s, fc_new))
                dv += slider_loss(k, ends)
        if n_tangents:
            tangents.countdown[0] -= 1
            if tangents.countdown[0] == 0:
                tangents.countdown[0] = tangents.every
                if runs:
                    apply_run(tangents)
                renormalise(tangents, norms)
        if events and (fc_new != 0.0 or fc != 0.0):
            impact_event(
                record.events, record.event_count, (n - 1) * k.dt, k.dt, frac, (fc_new, fc),
                (tip_v_old, x_v_old),
            )  # fmt: skip
        if sticks:  # the held slider's friction: rail.friction's k_r x − fc
            stick_event(
                record.sticks, record.stick_count, (n - 1) * k.dt, k.dt,
                (x_start, xd_start, x, xd, xa), k.k_r * x - fc_new, n == 1,
            )  # fmt: skip
        stats = add_step(stats, u[0], x, fc_new, fc, tip_v_old, x_v_old, stuck_step(k.F_r, xd, xa))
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

    if runs:
        apply_run(tangents)
    state = State(u, v, a, n, x, xd, xa, fc, xprev, cs, sn, g_old, p2_old, w_sup, w_vis)
    if code == status.OK and too_deep(stats, k.kappa, k.g1, k.g2):
        code = status.DEEP_PENETRATION
    return state, stats, code
