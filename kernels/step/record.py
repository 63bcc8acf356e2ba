"""What a single run records: a sample row of the state, and the energy it keeps account of.

``sample`` writes one row (columns ``containers.COLUMN``) and, on request, the whole beam;
``work_increments`` integrates, step by step, the work of the support and the viscous loss
in the scheme's own energy balance (numerics §2). ``kernels.point.single_run.advance`` calls both;
the
sweep's kernels record only the tip and slider and need neither.
"""

import numpy as np

from kernels.containers import (
    COLUMN,
    EVENT,
    FIRST_ENERGY_COLUMN,
    FORCING_CONSISTENT,
    FORCING_PAPER,
    N_EVENT_COLUMNS,
    N_STICK_COLUMNS,
    STICK,
    Stats,
)
from kernels.jit import njit
from kernels.step.banded import h_matvec


@njit(nogil=True, cache=True, inline="always")
def weight(i, h):
    """Diagonal of W = h·diag(½, 1, …, 1): half a cell at the free end (numerics §2)."""
    return 0.5 * h if i == 0 else h


@njit(nogil=True, cache=True)
def work_increments(k, factors, u_old, v_old, u, v, drive_pairs, scratch):
    """Work of the support and viscous loss over one step, in the scheme's own balance.

    ``drive_pairs`` holds (value at t_n, value at t_{n+1}) of φ, φ' and φ''. For the
    trapezoidal rule (α = 0) the discrete energy of numerics §2 changes by exactly
    ΔH = ΔW_support − ΔW_viscous (+ the contact spring's trapezoid error), with, in the
    midpoint state ū, v̄ (the averages over the step):

    consistent, w = u − φ, r = v − φ' (relative motion):
        ΔW_support = −(Wc)ᵀ(a² w̄ Δφ + d̄ r̄ φ̄' Δt),  c = (−1, +4)/h⁴ in rows M−2, M−1,
        ΔW_viscous = −Δt d̄ r̄ᵀWℍr̄ ≥ 0;
    paper (the transformed system of seed (3.5)):
        ΔW_support = Δt f̄(t)ᵀW v̄ with f̄ averaged over the step,  ΔW_viscous = −Δt d̄ v̄ᵀWℍv̄.

    A trapezoid of the power instead would miss most of the loss of the overdamped
    modes (their decay rate d·ω² is far above 1/Δt). ``scratch``: two arrays of M.
    """
    phi, phi_dot, phi_dd = drive_pairs
    mid, hmid = scratch
    fa, fb = factors.fa, factors.fb
    M = u.shape[0]
    h, a2, dbar, dt = k.h, k.a2, k.dbar, k.dt
    h4 = h**4
    phid_mid = 0.5 * (phi_dot[0] + phi_dot[1])
    if k.forcing == FORCING_CONSISTENT:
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


@njit(nogil=True, cache=True, inline="always")
def stop_energy(k, s):
    """½κ[(s − g2)₊² + (−s − g1)₊²]: the stops' elastic energy at the gap s."""
    pen = max(s - k.g2, 0.0) + max(-s - k.g1, 0.0)
    return 0.5 * k.kappa * pen * pen


@njit(nogil=True, cache=True)
def slider_loss(k, ends):
    """The energy the rail and the stops' damping took over one step (numerics §14), from
    ``ends`` = ((x, ẋ, s, fc) at its start, at its end): the rail's damper c_r·ẋ̄²Δt with
    ẋ̄ the step's mean velocity (the trapezoidal rule's own), its friction F_r·|Δx| (the
    slip's work; a stuck slider does not move), and with c_s the stops' damping as the work
    fc̄·Δs done on them less the elastic energy they stored."""
    (x0, xd0, s0, fc0), (x1, xd1, s1, fc1) = ends
    loss = 0.0
    if k.c_r > 0.0:
        mean = 0.5 * (xd0 + xd1)
        loss += k.dt * k.c_r * mean * mean
    if k.F_r > 0.0:
        loss += k.F_r * abs(x1 - x0)
    if k.c_s > 0.0:
        loss += 0.5 * (fc0 + fc1) * (s1 - s0) - (stop_energy(k, s1) - stop_energy(k, s0))
    return loss


@njit(nogil=True, cache=True)
def sample(k, factors, state, energy, row, snap, scratch):
    """Write one recorded sample (columns ``COLUMN``) and, if ``snap`` has M+1 entries, the
    beam.

    Recorded displacements are true ones: u = ū + ηφ in the paper variant (η(0) = 0, so
    the tip is ū₀ either way). Energies (numerics §2) are those whose balance the run keeps:
    kinetic ½vᵀWv, elastic −½a²wᵀWℍw, contact ½κ[(s−g2)₊² + (−s−g1)₊²] = ½fc²/κ (without
    the stops' damping), slider ½mẋ² + ½k_r x²;
    w = u − φ (consistent) or ū (paper). Without ``energy`` those columns are NaN.
    ``scratch``: two arrays of M.
    """
    u, v = state.u, state.v
    fa = factors.fa
    rel, hrel = scratch
    M = u.shape[0]
    h = k.h
    phi = k.E * state.sin
    paper = k.forcing == FORCING_PAPER
    row[COLUMN.tip] = u[0]
    row[COLUMN.tip_velocity] = v[0]  # η(0) = 0: the paper variant's tip velocity is v̄₀ too
    row[COLUMN.slider] = state.x
    row[COLUMN.slider_velocity] = state.xd
    row[COLUMN.contact_force] = state.fc
    row[COLUMN.support] = phi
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
            ela -= 0.5 * k.a2 * weight(i, h) * rel[i] * hrel[i]
        # ½κ·pen² written as ½fc²/κ (pen = |fc|/κ): exact at any κ, where ½κ(s − g)² would
        # multiply the rounding of s − g by κ (κ = 1e300: 1e267 of energy from nothing)
        fc = state.fc
        row[COLUMN.kinetic_energy] = kin
        row[COLUMN.elastic_energy] = ela
        if k.c_s > 0.0:  # the damped stops' force is not κ·penetration: from the gap
            row[COLUMN.contact_energy] = stop_energy(k, u[0] - state.x)
        else:
            row[COLUMN.contact_energy] = 0.5 * fc * (fc / k.kappa)
        row[COLUMN.slider_energy] = 0.5 * k.m * state.xd**2 + 0.5 * k.k_r * state.x**2
        row[COLUMN.support_work] = state.support_work
        row[COLUMN.viscous_dissipation] = state.viscous_loss
    else:
        for j in range(FIRST_ENERGY_COLUMN, row.shape[0]):
            row[j] = np.nan


@njit(nogil=True, cache=True, inline="always")
def crossing(a, b, level):
    """Where in [0, 1] the line from a to b crosses ``level`` (0 if a = b)."""
    if a == b:
        return 0.0
    return min(max((level - a) / (b - a), 0.0), 1.0)


@njit(nogil=True, cache=True, inline="always")
def linear_fraction(s_old, p, s, fc, fc_new, g1, g2):
    """Where in a step that is not split (``kernels.step.events``) the gap crosses the stop of
    an onset (fc = 0 → fc_new ≠ 0: the free-flight gap from ``s_old`` to ``p``) or of a
    release (fc ≠ 0 → 0: from ``s_old`` to ``s``), linearly; 0 for any other step."""
    if fc == 0.0 and fc_new != 0.0:
        return crossing(s_old, p, g2 if fc_new > 0.0 else -g1)
    if fc != 0.0 and fc_new == 0.0:
        return crossing(s_old, s, g2 if fc > 0.0 else -g1)
    return 0.0


@njit(nogil=True, cache=True)
def impact_event(events, count, t_old, dt, frac, forces, approach):
    """Advance the impact events over one step from t_old that had contact at either end.

    ``frac`` is where in the step the gap crosses the stop (an onset or a release): the
    located crossing of a split step (``split.split_step``), else ``linear_fraction``;
    ``approach`` = (tip_v, x_v) the approach velocities of an onset, at that crossing (at the
    step's start where not split); ``forces`` = (fc_new, fc) the contact force at the step's
    end and start. An onset (fc = 0 → fc_new ≠ 0) opens an event at t_old + frac·dt; the
    release (fc ≠ 0 → 0) closes it there. ``count``: Record.event_count.
    """
    fc_new, fc = forces
    tip_v, x_v = approach
    if fc == 0.0:  # onset
        i = count[0]
        if i >= events.shape[0]:
            count[2] += 1
            return
        upper = fc_new > 0.0
        events[i, EVENT.impact_time] = t_old + frac * dt
        events[i, EVENT.impact_stop] = 1.0 if upper else -1.0
        events[i, EVENT.impact_tip_velocity] = tip_v
        events[i, EVENT.impact_slider_velocity] = x_v
        events[i, EVENT.impact_duration] = np.nan
        events[i, EVENT.impact_peak_force] = abs(fc_new)
        count[1] = 1
    elif count[1] == 1:  # an open event: in contact since its onset
        i = count[0]
        if fc_new != 0.0:
            events[i, EVENT.impact_peak_force] = max(
                events[i, EVENT.impact_peak_force], abs(fc_new)
            )
        else:  # release
            events[i, EVENT.impact_duration] = t_old + frac * dt - events[i, EVENT.impact_time]
            count[0] = i + 1
            count[1] = 0


@njit(nogil=True, cache=True)
def stick_event(sticks, count, t_old, dt, ends, f_hold, first):
    """Advance the slider's stick phases over one step from t_old (F_r > 0, numerics §14).

    ``ends`` = (x, ẋ) at the step's start and (x, ẋ, ẍ) at its end; the slider is stuck at
    the end where ẋ = ẍ = 0 exactly (rail.stuck sets both; a slip never ends on both). A
    stick onset (moving at the start, or the run's ``first`` step) opens a phase at
    t_old + θΔt, θ from the held position x_st = x + ½θΔt·ẋ of rail.friction (exact; in a
    step also split at a contact crossing, its whole-step value); each stuck step keeps the
    largest |``f_hold``|, the friction that holds the slider; the first step that slips
    again closes it at its start, where the friction's rule takes the slip from
    (rail.friction). ``count``: Record.stick_count, as impact_event's.
    """
    x0, xd0, x, xd, xa = ends
    stuck = xd == 0.0 and xa == 0.0
    if stuck and count[1] == 0 and (xd0 != 0.0 or first):  # onset
        i = count[0]
        if i >= sticks.shape[0]:
            count[2] += 1
            return
        theta = 0.0
        if xd0 != 0.0:
            theta = min(max(2.0 * (x - x0) / (dt * xd0), 0.0), 1.0)
        sticks[i, STICK.stick_time] = t_old + theta * dt
        sticks[i, STICK.stick_position] = x
        sticks[i, STICK.stick_slider_velocity] = xd0
        sticks[i, STICK.stick_duration] = np.nan
        sticks[i, STICK.stick_peak_force] = abs(f_hold)
        count[1] = 1
    elif stuck and count[1] == 1:
        i = count[0]
        sticks[i, STICK.stick_peak_force] = max(sticks[i, STICK.stick_peak_force], abs(f_hold))
    elif count[1] == 1:  # slips again
        i = count[0]
        sticks[i, STICK.stick_duration] = t_old - sticks[i, STICK.stick_time]
        count[0] = i + 1
        count[1] = 0


@njit(nogil=True, cache=True)
def new_stats() -> Stats:
    """An empty accumulator: counts 0, extremes at ∓inf (speeds ≥ 0: their max at 0)."""
    inf = np.inf
    return Stats(0.0, 0.0, 0.0, 0.0, 0.0, inf, -inf, 0.0, inf, -inf, 0.0, 0.0, 0.0)


@njit(nogil=True, cache=True)
def max_contact_force(stats) -> float:
    return max(stats.fc_pos_max, stats.fc_neg_max)


@njit(nogil=True, cache=True)
def max_penetration(stats, kappa: float) -> float:
    """Largest penetration |fc|/κ; dividing the largest force is exact: x ↦ x/κ is monotone."""
    return max_contact_force(stats) / kappa


@njit(nogil=True, cache=True)
def too_deep(stats, kappa: float, g1: float, g2: float) -> bool:
    """True if a stop was penetrated by more than its own gap (status DEEP_PENETRATION).
    A stop at gap 0 touches the tip at rest: a linear spring, never "too deep"."""
    return (g2 > 0.0 and stats.fc_pos_max / kappa > g2) or (
        g1 > 0.0 and stats.fc_neg_max / kappa > g1
    )


@njit(cache=True)
def no_events():
    """(events, event_count, sticks, stick_count) of a Record that records no impact events
    and no stick phases."""
    count, stick_count = np.zeros(3, dtype=np.int64), np.zeros(3, dtype=np.int64)
    return np.empty((0, N_EVENT_COLUMNS)), count, np.empty((0, N_STICK_COLUMNS)), stick_count
