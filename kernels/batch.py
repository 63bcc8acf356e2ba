"""A block of sweep points advanced in lockstep: the HHT step of ``kernels.hht`` on lanes.

Structure of arrays with the lane index innermost, so that every loop of the step runs over
lanes and vectorises (AVX-512: eight float64 lanes per instruction). All of a block's state,
constants and factors live in ONE flat buffer at offsets that are compile-time multiples of
LANES: LLVM then proves that no two lane groups overlap and SLP-vectorises each lane loop
(``kernels/__init__.py`` turns Numba's SLP vectoriser on). Separate arrays defeat this:
Numba cannot tell LLVM they do not alias. The step reads and writes the buffer through
``kernels.lanes.get``/``put``/``add``, which skip Numba's negative-index wraparound: its
per-element select kept the stencil scalar. The banded solve carries its previous rows in
registers (``kernels.lanes``), so its recurrences are not paced by store-to-load trips.

Each lane has its own constants and its own LU factors of S (points differ in Δt_p and d),
so a block may mix any (ω, m, κ, d). The arithmetic of every lane is, operation for
operation, that of :func:`kernels.hht.advance` (no fastmath, no reassociation), so a lane's
results are bitwise those of the single-run kernel; ``tests/test_batch.py`` checks it.

Points need different numbers of steps (Δt_p depends on ω), so the lanes form a pool: a
lane whose point is done is reduced and refilled with the next point at once. That
bookkeeping (window starts, samples, ends, refills) runs between blocks of steps inside
which no lane needs it, and the step itself (:func:`_step`) is a function of its own.
"""

import math

import numpy as np
from numba import njit

from kernels import banded, hht, lanes, status
from kernels.lanes import add, get, lanewise, load, put, store
from kernels.window import finish_point, point_time_step, total_steps

LANES = lanes.WIDTH  # 8: one AVX-512 vector of float64; a block's state (~20 KiB) stays in L1


# --- the block buffer: header rows (one value per lane), then NV rows per beam node -------
# header: the constants of kernels.hht (K_* rows), then the scalar state and statistics
H_K = 0
H_X = hht.N_K
H_XD, H_XA, H_FC, H_XPREV = H_X + 1, H_X + 2, H_X + 3, H_X + 4
H_COS, H_SIN, H_GOLD, H_P2OLD = H_X + 5, H_X + 6, H_X + 7, H_X + 8
H_GW, H_P2W, H_GNEW, H_PHIDD = H_X + 9, H_X + 10, H_X + 11, H_X + 12
H_FCNEW, H_BAD = H_X + 13, H_X + 14
H_CFC = H_X + 15  # cf·fc_{n+1}, the factor of w in the new acceleration
H_FCALPHA = H_X + 16  # α(2/h)fc_n, added to row 0 of r in the monolithic scheme
H_Z0 = H_X + 17  # ẑ₀, the tip's row of S⁻¹r, for the contact
H_STATS = H_X + 18
N_HEADER = H_STATS + hht.N_STATS
# per node i: displacement, velocity, acceleration, the first sweep's y, w = S⁻¹e₀, the
# five UL factors f[0 … 4, i], forcing shapes
V_U, V_V, V_A, V_Y, V_W = 0, 1, 2, 3, 4
V_F = 5  # five rows: f[0 … 4, i] of banded.ul_factor
V_FA, V_FB = 10, 11
NV = 12
# per-lane bookkeeping of the pool: integer rows, then float rows
LN_POINT, LN_N, LN_N1, LN_TOTAL, LN_EVERY, LN_COUNTDOWN, LN_WRITTEN, LN_CODE = range(8)
N_LANE_INT = 8
LF_DT, LF_XSTART = 0, 1
N_LANE_FLOAT = 2


# the step's scalar arithmetic (kernels.banded, kernels.hht) on eight lanes
row_free0, row_free1, row_interior, row_clamp, row_last = (
    lanewise(f)
    for f in (
        banded.row_free0,
        banded.row_free1,
        banded.row_interior,
        banded.row_clamp,
        banded.row_last,
    )
)
sweep_row, sweep_row_end = lanewise(banded.sweep_row), lanewise(banded.sweep_row_end)
back_row, back_row_tip = lanewise(banded.back_row), lanewise(banded.back_row_tip)
back_row_next = lanewise(banded.back_row_next)
bracket, add_forcing = lanewise(hht.bracket), lanewise(hht.add_forcing)
new_acceleration = lanewise(hht.new_acceleration)
newmark_u, newmark_v = lanewise(hht.newmark_u), lanewise(hht.newmark_v)
plus = lanewise(lanes.plus)


@njit(inline="always")
def _bracket(B, o, zu, zv, za):
    """The bracket of hht.advance at the node whose rows start at ``o``."""
    return bracket(
        zu, load(B, o + V_U * LANES), zv, load(B, o + V_V * LANES), za, load(B, o + V_A * LANES)
    )


@njit(inline="always")
def _forced(r, B, o, p2_w, g_w):
    """Row r of the node at ``o`` plus its support forcing (hht.add_forcing)."""
    return add_forcing(r, load(B, o + V_FA * LANES), p2_w, load(B, o + V_FB * LANES), g_w)


@njit(inline="always")
def _update(B, o, z, cfc, dt, c1, c2, bdt2, gdt):
    """The new acceleration and the Newmark updates of the node at ``o`` (hht.advance)."""
    L = LANES
    a = load(B, o + V_A * L)
    an = new_acceleration(z, cfc, load(B, o + V_W * L))
    v = load(B, o + V_V * L)
    store(B, o + V_U * L, newmark_u(load(B, o + V_U * L), dt, v, c1, a, bdt2, an))
    store(B, o + V_V * L, newmark_v(v, c2, a, gdt, an))
    store(B, o + V_A * L, an)


# error_model="numpy": idle lanes (no point left for them) hold zeros and divide by a zero
# Δt; IEEE inf/NaN there is harmless and ignored, and no per-division check is compiled in.
@njit(nogil=True, cache=True, error_model="numpy")
def run_chunk_batched(
    points,
    fixed,
    M,
    scheme,
    forcing,
    alpha,
    dt,
    transient_periods,
    record_periods,
    S,
    period_max,
    period_tol,
    max_resolution,
    tips,
    summary,
    strobe,
    periods,
    codes,
):
    """``reduce.run_chunk`` with LANES points advanced in lockstep, bitwise the same.

    A pool of LANES lanes: each takes the next point (longest first), and when its point's
    window ends the lane is reduced (``window.finish_point``) and refilled, so lanes never
    wait for each other; only the last points of a chunk leave lanes idle.
    points: (n, 4) of (omega, m, kappa, d); fixed: (E, g1, g2, x0, xdot0, a2); outputs as
    ``reduce.run_chunk``.
    """
    L = LANES  # a compile-time constant: each lane loop below is one vector
    E, g1, g2, a2 = fixed[0], fixed[1], fixed[2], fixed[5]
    staggered = scheme == hht.SCHEME_STAGGERED
    n_samples = record_periods * S
    # 64-byte aligned: every lane group is then one cache line, and a store of row i is
    # forwarded whole to the load of it in row i+1 of the banded solve (25 % faster here)
    size = (N_HEADER + NV * M) * L
    raw = np.zeros(size + 8)
    first = ((-raw.ctypes.data) % 64) // 8
    B = raw[first : first + size]
    NB = N_HEADER * L  # offset of node 0
    order = np.argsort(
        -total_steps(points, dt, S, M, max_resolution, transient_periods + record_periods),
        kind="mergesort",
    )
    counters = np.zeros((N_LANE_INT, L), dtype=np.int64)  # per-lane counters, rows LN_*
    counters[LN_POINT] = -1
    lane_f = np.zeros((N_LANE_FLOAT, L))  # per-lane Δt_p and slider at the window's start
    lane_point, n_lane, n1, total = (
        counters[LN_POINT],
        counters[LN_N],
        counters[LN_N1],
        counters[LN_TOTAL],
    )
    every, countdown, written = counters[LN_EVERY], counters[LN_COUNTDOWN], counters[LN_WRITTEN]
    lane_code = counters[LN_CODE]
    lane_dt, x_start = lane_f[LF_DT], lane_f[LF_XSTART]
    config = (M, scheme, forcing, alpha, dt, transient_periods, record_periods, S, max_resolution)
    out = (tips, summary, strobe, periods, codes)
    samples = np.zeros((L, n_samples + 1, 3))
    stats = np.empty(hht.N_STATS)
    next_point = 0
    f_lo = M - 2 if forcing == hht.FORCING_CONSISTENT else 0
    while True:
        # per-lane bookkeeping after the last step: end of transient, samples, end of the
        # window; a lane that is done (or has never run) is reduced and takes the next point
        busy = 0
        for l in range(L):
            n = n_lane[l]
            done = False
            if lane_point[l] < 0:
                pass
            elif B[H_BAD * L + l] != 0.0:
                lane_code[l] = status.NONFINITE
                done = True
            else:
                if n == n1[l]:
                    if _too_deep(B, l, g1, g2):
                        lane_code[l] = status.DEEP_PENETRATION
                    _start_window(B, NB, l, samples, x_start, written)
                elif n > n1[l]:
                    countdown[l] -= 1
                    if countdown[l] == 0:
                        countdown[l] = every[l]
                        j = written[l]
                        samples[l, j, 0] = B[NB + V_U * L + l]
                        samples[l, j, 1] = B[NB + V_V * L + l]
                        samples[l, j, 2] = B[H_X * L + l]
                        written[l] = j + 1
                if n == total[l]:
                    if _too_deep(B, l, g1, g2):
                        lane_code[l] = status.DEEP_PENETRATION  # the window's own verdict
                    done = True
            if done:
                p = lane_point[l]
                for c in range(hht.N_STATS):
                    stats[c] = B[(H_STATS + c) * L + l]
                finish_point(
                    p,
                    points[p],
                    M,
                    lane_dt[l],
                    lane_code[l],
                    stats,
                    x_start[l],
                    B[H_X * L + l],
                    samples[l],
                    record_periods,
                    S,
                    period_max,
                    period_tol,
                    tips,
                    summary,
                    strobe,
                    periods,
                    codes,
                )
            if done or (lane_point[l] < 0 and next_point < points.shape[0]):
                next_point, started = _fill_lane(
                    B,
                    NB,
                    l,
                    points,
                    order,
                    next_point,
                    fixed,
                    config,
                    counters,
                    lane_f,
                    samples,
                    out,
                )
                busy += started
            elif lane_point[l] >= 0:
                busy += 1
        if busy == 0:
            break

        # steps every lane can take before it next needs the bookkeeping above: to its
        # window's start, its next sample (the window's end is one) or its next resync
        k = hht.PHASE_RESYNC
        for l in range(L):
            if lane_point[l] >= 0:
                n = n_lane[l]
                ahead = n1[l] - n if n < n1[l] else countdown[l]
                k = min(k, ahead, hht.PHASE_RESYNC - n % hht.PHASE_RESYNC)
        for l in range(L):
            if lane_point[l] >= 0 and n_lane[l] >= n1[l]:
                countdown[l] -= k - 1  # the bookkeeping takes the last one
        for s in range(k):
            _step(B, M, E, a2, alpha, g1, g2, staggered, f_lo, n_lane, k if s == k - 1 else 0)
        for l in range(L):
            n_lane[l] += k


@njit(nogil=True, cache=True, error_model="numpy")
def _step(B, M, E, a2, alpha, g1, g2, staggered, f_lo, n_lane, resync_at):
    """One HHT step of every lane (hht.advance, operation for operation).

    ``n_lane`` holds each lane's step count before the block this step belongs to; the
    exact drive phase replaces the rotation where n_lane + ``resync_at`` is a multiple of
    PHASE_RESYNC (``resync_at`` > 0 only on a block's last step, the only one that can be).
    """
    L = LANES
    S_ = NV * L
    NB = N_HEADER * L
    # drive phase at t_{n+1} (hht.advance): a rotation for every lane, then the exact
    # values for the lanes whose own step count reaches a multiple of PHASE_RESYNC
    for l in range(L):
        cs, sn = get(B, H_COS * L + l), get(B, H_SIN * L + l)
        cdt, sdt = get(B, (H_K + hht.K_COS_DT) * L + l), get(B, (H_K + hht.K_SIN_DT) * L + l)
        put(B, H_COS * L + l, cs * cdt - sn * sdt)
        put(B, H_SIN * L + l, sn * cdt + cs * sdt)
    if resync_at > 0:  # the last step of a block (run_chunk_batched): n + resync_at
        for l in range(L):
            n = n_lane[l] + resync_at
            if n % hht.PHASE_RESYNC == 0:
                arg = get(B, (H_K + hht.K_OMEGA) * L + l) * n * get(B, (H_K + hht.K_DT) * L + l)
                put(B, H_COS * L + l, math.cos(arg))
                put(B, H_SIN * L + l, math.sin(arg))
    for l in range(L):
        omega = get(B, (H_K + hht.K_OMEGA) * L + l)
        sn = get(B, H_SIN * L + l)
        opa = get(B, (H_K + hht.K_OPA) * L + l)
        phi = E * sn
        phi_dot = E * omega * get(B, H_COS * L + l)
        phi_dd = -E * omega * omega * sn
        g_new = a2 * phi + get(B, (H_K + hht.K_DBAR) * L + l) * phi_dot
        put(B, H_PHIDD * L + l, phi_dd)
        put(B, H_GNEW * L + l, g_new)
        put(B, H_GW * L + l, opa * g_new - alpha * get(B, H_GOLD * L + l))
        put(B, H_P2W * L + l, opa * phi_dd - alpha * get(B, H_P2OLD * L + l))

    # r = ℍ·bracket + forcing (hht.advance), and at once the first sweep of ẑ = S⁻¹r
    # (banded.ul_solve), clamp to tip: row i needs the brackets of nodes i−2 … i+2 and
    # y_{i+1}, y_{i+2}, all carried in registers; only y is stored
    if not staggered:
        for l in range(L):
            alpha_two_h = alpha * get(B, (H_K + hht.K_TWO_H) * L + l)
            put(B, H_FCALPHA * L + l, alpha_two_h * get(B, H_FC * L + l))
    zu = load(B, (H_K + hht.K_ZU) * L)
    zv = load(B, (H_K + hht.K_ZV) * L)
    za = load(B, (H_K + hht.K_ZA) * L)
    p2_w = load(B, H_P2W * L)
    g_w = load(B, H_GW * L)
    z4 = _bracket(B, NB + (M - 1) * S_, zu, zv, za)  # z4 … z0: nodes i+2 … i−2
    z3 = _bracket(B, NB + (M - 2) * S_, zu, zv, za)
    z2 = _bracket(B, NB + (M - 3) * S_, zu, zv, za)
    z1 = _bracket(B, NB + (M - 4) * S_, zu, zv, za)
    o = NB + (M - 1) * S_  # row M−1, then M−2 (f_lo ≤ M−2: both carry the forcing)
    r = _forced(row_last(z2, z3, z4), B, o, p2_w, g_w)
    y4 = r
    store(B, o + V_Y * L, y4)
    o -= S_
    r = _forced(row_clamp(z1, z2, z3, z4), B, o, p2_w, g_w)
    y3 = sweep_row_end(r, load(B, o + (V_F + 1) * L), y4)
    store(B, o + V_Y * L, y3)
    for j in range(M - 4):  # rows i = M−3 … 2
        i = M - 3 - j
        o = NB + i * S_
        z0 = _bracket(B, o - 2 * S_, zu, zv, za)
        r = row_interior(z0, z1, z2, z3, z4)
        if i >= f_lo:
            r = _forced(r, B, o, p2_w, g_w)
        y2 = sweep_row(r, load(B, o + V_F * L), y4, load(B, o + (V_F + 1) * L), y3)
        store(B, o + V_Y * L, y2)
        z4, z3, z2, z1 = z3, z2, z1, z0
        y4, y3 = y3, y2
    # rows 1 and 0: z1 … z4 now hold the brackets of nodes 0 … 3, y3 and y4 rows 2, 3
    o = NB + S_
    r = row_free1(z1, z2, z3, z4)
    if f_lo <= 1:
        r = _forced(r, B, o, p2_w, g_w)
    y2 = sweep_row(r, load(B, o + V_F * L), y4, load(B, o + (V_F + 1) * L), y3)
    store(B, o + V_Y * L, y2)
    o = NB
    r = row_free0(z1, z2, z3)
    if f_lo <= 0:
        r = _forced(r, B, o, p2_w, g_w)
    if not staggered:
        r = plus(r, load(B, H_FCALPHA * L))
    y1 = sweep_row(r, load(B, o + V_F * L), y3, load(B, o + (V_F + 1) * L), y2)
    # the second sweep starts at the tip: ẑ₀ first, for the contact
    x0 = back_row_tip(y1, load(B, o + (V_F + 2) * L))
    store(B, H_Z0 * L, x0)

    # contact: hht.solve_gap without branches (the same arithmetic on each path)
    ur = NB + V_U * L
    for l in range(L):
        dt_l = get(B, (H_K + hht.K_DT) * L + l)
        c1_l = get(B, (H_K + hht.K_C1) * L + l)
        bdt2_l = get(B, (H_K + hht.K_BDT2) * L + l)
        fc = get(B, H_FC * L + l)
        x = get(B, H_X * L + l)
        u0_pred = (
            get(B, ur + l)
            + dt_l * get(B, NB + V_V * L + l)
            + c1_l * get(B, NB + V_A * L + l)
            + bdt2_l * get(B, H_Z0 * L + l)
        )
        # staggered: the slider frozen at x_n (x_pred = x, no α-term); a select, not a
        # branch, so that the loop stays one basic block and vectorises
        x_pred = x + dt_l * get(B, H_XD * L + l) + c1_l * get(B, H_XA * L + l)
        p_mono = u0_pred - x_pred + bdt2_l * get(B, (H_K + hht.K_ALPHA_M) * L + l) * fc
        p_stag = u0_pred - x
        p = p_stag if staggered else p_mono
        qk = get(B, (H_K + hht.K_QK) * L + l)
        inv = get(B, (H_K + hht.K_INV_1PQK) * L + l)
        kappa = get(B, (H_K + hht.K_KAPPA) * L + l)
        s_hi = (p + qk * g2) * inv
        s_lo = (p - qk * g1) * inv
        s = s_hi if p > g2 else (s_lo if p < -g1 else p)
        fc_hi = kappa * (s - g2)
        fc_lo = kappa * (s + g1)
        put(B, H_FCNEW * L + l, fc_hi if p > g2 else (fc_lo if p < -g1 else 0.0))
        finite = abs(s) < 1e300
        put(B, H_BAD * L + l, max(get(B, H_BAD * L + l), 0.0 if finite else 1.0))

    # beam: the rest of the second sweep, tip to clamp, and with each ẑ_i at once
    # a_{n+1} = ẑ − cf·fc·w and the Newmark updates of node i (hht.advance)
    for l in range(L):
        put(B, H_CFC * L + l, get(B, (H_K + hht.K_CF) * L + l) * get(B, H_FCNEW * L + l))
    cfc = load(B, H_CFC * L)  # k_*: per-lane constants of hht, one tuple each
    k_dt = load(B, (H_K + hht.K_DT) * L)
    k_c1 = load(B, (H_K + hht.K_C1) * L)
    k_c2 = load(B, (H_K + hht.K_C2) * L)
    k_bdt2 = load(B, (H_K + hht.K_BDT2) * L)
    k_gdt = load(B, (H_K + hht.K_GDT) * L)
    _update(B, NB, x0, cfc, k_dt, k_c1, k_c2, k_bdt2, k_gdt)
    o = NB + S_
    x1 = back_row_next(
        load(B, o + V_Y * L), load(B, o + (V_F + 2) * L), load(B, o + (V_F + 3) * L), x0
    )
    _update(B, o, x1, cfc, k_dt, k_c1, k_c2, k_bdt2, k_gdt)
    for i in range(2, M):
        o = NB + i * S_
        x2 = back_row(
            load(B, o + V_Y * L),
            load(B, o + (V_F + 2) * L),
            load(B, o + (V_F + 4) * L),
            x0,
            load(B, o + (V_F + 3) * L),
            x1,
        )
        _update(B, o, x2, cfc, k_dt, k_c1, k_c2, k_bdt2, k_gdt)
        x0, x1 = x1, x2
    # slider
    if staggered:
        for l in range(L):
            dt_l = get(B, (H_K + hht.K_DT) * L + l)
            xa_new = get(B, H_FCNEW * L + l) * get(B, (H_K + hht.K_INV_M) * L + l)
            x = get(B, H_X * L + l)
            x_new = 2.0 * x - get(B, H_XPREV * L + l) + dt_l * dt_l * xa_new
            put(B, H_XD * L + l, (x_new - x) / dt_l + 0.5 * dt_l * xa_new)
            put(B, H_XPREV * L + l, x)
            put(B, H_X * L + l, x_new)
            put(B, H_XA * L + l, xa_new)
    else:
        for l in range(L):
            dt_l = get(B, (H_K + hht.K_DT) * L + l)
            inv_m = get(B, (H_K + hht.K_INV_M) * L + l)
            fc_new = get(B, H_FCNEW * L + l)
            x = get(B, H_X * L + l)
            xa = get(B, H_XA * L + l)
            opa = get(B, (H_K + hht.K_OPA) * L + l)
            xa_new = opa * fc_new * inv_m - get(B, (H_K + hht.K_ALPHA_M) * L + l) * get(
                B, H_FC * L + l
            )
            put(
                B,
                H_X * L + l,
                x
                + (
                    dt_l * get(B, H_XD * L + l)
                    + get(B, (H_K + hht.K_C1) * L + l) * xa
                    + get(B, (H_K + hht.K_BDT2) * L + l) * xa_new
                ),
            )
            add(
                B,
                H_XD * L + l,
                (
                    get(B, (H_K + hht.K_C2) * L + l) * xa
                    + get(B, (H_K + hht.K_GDT) * L + l) * xa_new
                ),
            )
            put(B, H_XA * L + l, xa_new)

    # statistics (hht.advance), then this step's values become the old ones
    T = H_STATS * L
    for l in range(L):
        tip = get(B, ur + l)
        x = get(B, H_X * L + l)
        fc_new = get(B, H_FCNEW * L + l)
        fc = get(B, H_FC * L + l)
        add(B, T + hht.T_STEPS * L + l, 1.0)
        add(B, T + hht.T_TIP_SQ * L + l, tip * tip)
        put(B, T + hht.T_TIP_MIN * L + l, min(get(B, T + hht.T_TIP_MIN * L + l), tip))
        put(B, T + hht.T_TIP_MAX * L + l, max(get(B, T + hht.T_TIP_MAX * L + l), tip))
        put(B, T + hht.T_X_MIN * L + l, min(get(B, T + hht.T_X_MIN * L + l), x))
        put(B, T + hht.T_X_MAX * L + l, max(get(B, T + hht.T_X_MAX * L + l), x))
        touching = 1.0 if fc_new != 0.0 else 0.0
        was_free = 1.0 if fc == 0.0 else 0.0
        add(B, T + hht.T_CONTACT_STEPS * L + l, touching)
        add(B, T + hht.T_IMPACTS * L + l, touching * was_free)
        put(B, T + hht.T_FC_POS_MAX * L + l, max(get(B, T + hht.T_FC_POS_MAX * L + l), fc_new))
        put(B, T + hht.T_FC_NEG_MAX * L + l, max(get(B, T + hht.T_FC_NEG_MAX * L + l), -fc_new))
        put(B, H_FC * L + l, fc_new)
        put(B, H_GOLD * L + l, get(B, H_GNEW * L + l))
        put(B, H_P2OLD * L + l, get(B, H_PHIDD * L + l))


@njit(nogil=True, cache=True)
def _fill_lane(B, NB, l, points, order, next_point, fixed, config, counters, lane_f, samples, out):
    """Load the next point into lane ``l`` (NOTES §3 initial state, as hht.prepare).

    Points the staggered scheme refuses are reduced at once and skipped. Returns
    (next_point, 1 if the lane now runs a point else 0).
    """
    L = LANES
    E, g1, g2, x0, xdot0, a2 = fixed[0], fixed[1], fixed[2], fixed[3], fixed[4], fixed[5]
    M, scheme, forcing, alpha, dt, transient_periods, record_periods, S, max_resolution = config
    tips, summary, strobe, periods, codes = out
    lane_point, n_lane, n1, total = (
        counters[LN_POINT],
        counters[LN_N],
        counters[LN_N1],
        counters[LN_TOTAL],
    )
    every, countdown, written = counters[LN_EVERY], counters[LN_COUNTDOWN], counters[LN_WRITTEN]
    lane_code, lane_dt, x_start = counters[LN_CODE], lane_f[LF_DT], lane_f[LF_XSTART]
    while next_point < points.shape[0]:
        p = order[next_point]
        next_point += 1
        omega, m, kappa, d = points[p, 0], points[p, 1], points[p, 2], points[p, 3]
        dtp, steps = point_time_step(omega, dt, S, kappa, m, M, max_resolution)
        if scheme == hht.SCHEME_STAGGERED and dtp >= 2.0 * math.sqrt(m / kappa):
            # as hht.advance: refused, nothing run
            finish_point(
                p,
                points[p],
                M,
                dtp,
                status.STAGGERED_UNSTABLE,
                hht.new_stats(),
                0.0,
                0.0,
                samples[l],
                record_periods,
                S,
                1,
                1e-3,
                tips,
                summary,
                strobe,
                periods,
                codes,
            )
            continue
        k, lu, w, fa, fb, st, u, v, a = hht.prepare(
            M, a2, d, m, kappa, g1, g2, E, omega, x0, xdot0, alpha, dtp, scheme, forcing
        )
        for c in range(hht.N_K):
            B[(H_K + c) * L + l] = k[c]
        for i in range(M):
            o = NB + i * NV * L + l
            B[o + V_U * L], B[o + V_V * L], B[o + V_A * L], B[o + V_W * L] = u[i], v[i], a[i], w[i]
            for c in range(5):
                B[o + (V_F + c) * L] = lu[c, i]
            B[o + V_FA * L], B[o + V_FB * L] = fa[i], fb[i]
        B[H_X * L + l], B[H_XD * L + l] = st[hht.S_X], st[hht.S_XD]
        B[H_XA * L + l], B[H_FC * L + l] = st[hht.S_XA], st[hht.S_FC]
        B[H_XPREV * L + l] = st[hht.S_XPREV]
        B[H_COS * L + l], B[H_SIN * L + l] = st[hht.S_COS], st[hht.S_SIN]
        B[H_GOLD * L + l], B[H_P2OLD * L + l] = st[hht.S_GOLD], st[hht.S_P2OLD]
        B[H_BAD * L + l] = 0.0
        _reset_stats(B, l)
        lane_point[l] = p
        n_lane[l] = 0
        n1[l] = transient_periods * steps
        total[l] = n1[l] + record_periods * steps
        every[l] = steps // S
        countdown[l] = every[l]
        lane_code[l] = status.OK
        lane_dt[l] = dtp
        if n1[l] == 0:
            _start_window(B, NB, l, samples, x_start, written)
        return next_point, 1
    lane_point[l] = -1
    return next_point, 0


@njit(nogil=True, cache=True)
def _reset_stats(B, l):
    fresh = hht.new_stats()
    for c in range(hht.N_STATS):
        B[(H_STATS + c) * LANES + l] = fresh[c]


@njit(nogil=True, cache=True)
def _too_deep(B, l, g1, g2):
    stats = np.empty(hht.N_STATS)
    for c in range(hht.N_STATS):
        stats[c] = B[(H_STATS + c) * LANES + l]
    return hht.too_deep(stats, B[(H_K + hht.K_KAPPA) * LANES + l], g1, g2)


@njit(nogil=True, cache=True)
def _start_window(B, NB, l, samples, x_start, written):
    """The window's first sample and fresh statistics for lane ``l``."""
    L = LANES
    samples[l, 0, 0] = B[NB + V_U * L + l]
    samples[l, 0, 1] = B[NB + V_V * L + l]
    samples[l, 0, 2] = B[H_X * L + l]
    written[l] = 1
    x_start[l] = B[H_X * L + l]
    _reset_stats(B, l)
