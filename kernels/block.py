"""The block buffer of the batched kernel and one HHT step of all its lanes (NOTES §4–5).

A block is LANES sweep points advanced in lockstep: structure of arrays with the lane index
innermost, so that each operation of the step is one vector instruction for all lanes
(AVX-512: eight float64). All of a block's state, constants and factors live in ONE flat
buffer at offsets that are compile-time multiples of LANES: LLVM then proves that no two
lane groups overlap and vectorises (``kernels/__init__.py`` turns Numba's SLP vectoriser on);
separate arrays defeat this, since Numba cannot tell LLVM they do not alias. The step reads
and writes the buffer through ``kernels.lanes`` (no negative-index wraparound) and keeps
what it carries from one node to the next in registers, as 8-tuples.

:func:`step` is :func:`kernels.hht.advance`'s loop body, operation for operation: the rows
of ℍ, the UL sweeps and the Newmark updates are the scalar functions of ``kernels.banded``
and ``kernels.hht`` mapped over the lanes (``lanes.lanewise``), so every lane's results are
bitwise those of the single-run kernel. Its two passes over the nodes: clamp to tip, the
bracket, the stencil row and the first sweep of ẑ = S⁻¹r (only y is stored); then, from the
tip, ẑ₀ and the contact, and the second sweep with each node's update as its ẑ_i arrives.
"""

import math

from numba import njit

from kernels import banded, hht, lanes
from kernels.lanes import add, get, lanewise, load, put, store

LANES = lanes.WIDTH  # 8: one AVX-512 vector of float64; a block's state (~23 KiB) stays in L1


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


@njit(nogil=True, cache=True, error_model="numpy")
def step(B, M, E, a2, alpha, g1, g2, staggered, f_lo, n_lane, resync_at):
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
    # y_{i+1}, y_{i+2}, all carried in registers; only y is stored. (hht.advance calls
    # h_matvec with scale 1.0: an exact multiply, left out here.)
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
        q = get(B, (H_K + hht.K_Q) * L + l)
        inv = get(B, (H_K + hht.K_INV_Q_KAPPA) * L + l)
        fc_hi = (p - g2) * inv
        fc_lo = (p + g1) * inv
        fc_new = fc_hi if p > g2 else (fc_lo if p < -g1 else 0.0)
        s = p - q * fc_new  # p − q·0 = p when free, as hht.solve_gap returns
        put(B, H_FCNEW * L + l, fc_new)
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
            fc_new = get(B, H_FCNEW * L + l)
            xa = get(B, H_XA * L + l)
            opa = get(B, (H_K + hht.K_OPA) * L + l)
            inv_m = get(B, (H_K + hht.K_INV_M) * L + l)
            xa_new = opa * fc_new * inv_m - get(B, (H_K + hht.K_ALPHA_M) * L + l) * get(
                B, H_FC * L + l
            )
            x = hht.newmark_u(
                get(B, H_X * L + l),
                get(B, (H_K + hht.K_DT) * L + l),
                get(B, H_XD * L + l),
                get(B, (H_K + hht.K_C1) * L + l),
                xa,
                get(B, (H_K + hht.K_BDT2) * L + l),
                xa_new,
            )
            xd = hht.newmark_v(
                get(B, H_XD * L + l),
                get(B, (H_K + hht.K_C2) * L + l),
                xa,
                get(B, (H_K + hht.K_GDT) * L + l),
                xa_new,
            )
            put(B, H_X * L + l, x)
            put(B, H_XD * L + l, xd)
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
