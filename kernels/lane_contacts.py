"""The batched kernel's contact solve (``kernels.block``, :func:`lane_contact`), its friction
pass of the lanes with rail friction and the tangent lanes' contacts on their base lanes'
branches (numerics §9, §14), lane by lane, with the single-run kernel's own functions."""

from numba import njit

from kernels import hht
from kernels.lanes import lanewise, load, store
from kernels.layout import LANES, N_HEADER, NODE, ROW, lane, lane_constants, set_lane

gap_monolithic, contact = lanewise(hht.gap_monolithic), lanewise(hht.contact_branch, outputs=3)
rail_acceleration, tip_rate = lanewise(hht.rail_acceleration), lanewise(hht.tip_rate)
gap_rate = lanewise(hht.gap_rate)
ZEROS = (0.0,) * LANES


@njit(nogil=True, cache=True)
def tangent_contacts(B):
    """On tangent lanes, the contact of hht.tangent_step: the derivative on the branch its
    base lane's contact took this step (its ``p``, ``pv``, ``stick`` and ``hold`` rows),
    from the lane's own predictors; a stuck base holds the lane's δx (numerics §14)."""
    for l in range(LANES):
        if lane(B, ROW.tangent, l) != 0.0:
            base = int(lane(B, ROW.follow, l))
            stick = lane(B, ROW.stick, base)
            p, pv = lane(B, ROW.p, base), lane(B, ROW.pv, base)
            cs_k, g1, g2 = lane(B, ROW.cs_k, l), lane(B, ROW.g1, l), lane(B, ROW.g2, l)
            if stick != 0.0:
                dx_st = lane(B, ROW.x, l) + lane(B, ROW.hold, base) * lane(B, ROW.xd, l)
                ds, dfc = hht.tangent_contact(
                    p, pv, lane(B, ROW.u0_pred, l) - dx_st, lane(B, ROW.v0_pred, l),
                    lane(B, ROW.q_b, l), lane(B, ROW.inv_qb_kappa, l), cs_k, g1, g2,
                )  # fmt: skip
            else:
                dx_st = lane(B, ROW.x, l)
                ds, dfc = hht.tangent_contact(
                    p, pv, lane(B, ROW.p, l), lane(B, ROW.pv, l), lane(B, ROW.q, l),
                    lane(B, ROW.inv_q_kappa, l), cs_k, g1, g2,
                )  # fmt: skip
            set_lane(B, ROW.gap, l, ds)
            set_lane(B, ROW.fc_new, l, dfc)
            set_lane(B, ROW.stick, l, stick)
            set_lane(B, ROW.x_stick, l, dx_st)


@njit(nogil=True, cache=True)
def friction_pass(B):
    """hht.friction on each lane with F_r > 0 that is not a tangent lane, lane by lane
    (the single-run kernel's own function, and few lanes of most blocks have friction):
    from the rows the plain contact solve wrote (p, pv, u0_pred, v0_pred, rail, gap,
    fc_new), into them and rows d_x, d_v, stick, x_stick, hold (numerics §14)."""
    for l in range(LANES):
        F_r = lane(B, ROW.F_r, l)
        if F_r <= 0.0 or lane(B, ROW.tangent, l) != 0.0:
            continue
        k = lane_constants(B, l)
        s, fc_new, slide, branch = hht.friction(
            F_r, k, lane(B, ROW.p, l), lane(B, ROW.pv, l), lane(B, ROW.u0_pred, l),
            lane(B, ROW.v0_pred, l), lane(B, ROW.x, l), lane(B, ROW.xd, l),
            lane(B, ROW.xa, l), lane(B, ROW.fc, l), lane(B, ROW.rail, l),
        )  # fmt: skip
        set_lane(B, ROW.gap, l, s)
        set_lane(B, ROW.fc_new, l, fc_new)
        set_lane(B, ROW.p, l, branch[0])
        set_lane(B, ROW.pv, l, branch[1])
        set_lane(B, ROW.hold, l, branch[3])
        set_lane(B, ROW.rail, l, slide[0])
        set_lane(B, ROW.d_x, l, slide[1])
        set_lane(B, ROW.d_v, l, slide[2])
        set_lane(B, ROW.stick, l, slide[3])
        set_lane(B, ROW.x_stick, l, slide[4])


@njit(inline="always")
def _row(B, row):
    """Header row ``row`` of all lanes, as an 8-tuple (kernels.layout)."""
    return load(B, row * LANES)


@njit(inline="always")
def _set_row(B, row, x):
    store(B, row * LANES, x)


@njit(inline="always")
def _any(flags):
    """True if any lane's flag is non-zero."""
    f = flags
    return (f[0] + f[1] + f[2] + f[3]) + (f[4] + f[5] + f[6] + f[7]) != 0.0
@njit(inline="always")
def lane_contact(B, u0_pred, z0):
    """The monolithic contact solve of every lane (hht.predict, hht.solve_contact) from the
    tip's predictor ``u0_pred`` and ẑ₀ ``z0``: returns (p, pv, s, fc_new) of the branch
    taken, the rail's forces and the friction's stick into rows ``rail``, ``stick``,
    ``x_stick``, ``hold`` (numerics §14). The friction's pass (``lane_contacts.friction_pass``) runs
    only where some lane has F_r > 0."""
    x, xd, xa, fc = _row(B, ROW.x), _row(B, ROW.xd), _row(B, ROW.xa), _row(B, ROW.fc)
    dt, c1, c2 = _row(B, ROW.dt), _row(B, ROW.c1), _row(B, ROW.c2)
    bdt2, gdt, opa = _row(B, ROW.bdt2), _row(B, ROW.gdt), _row(B, ROW.opa)
    inv_m, alpha_m = _row(B, ROW.inv_m), _row(B, ROW.alpha_m)
    rail = rail_acceleration(
        x, xd, xa, dt, c1, c2, opa, _row(B, ROW.alpha), _row(B, ROW.c_r), _row(B, ROW.k_r),
        inv_m,
    )  # fmt: skip
    p = gap_monolithic(u0_pred, x, xd, xa, fc, dt, c1, bdt2, alpha_m, rail)
    v0_pred = tip_rate(load(B, N_HEADER * LANES + NODE.v * LANES), _tip_a(B), z0, c2, gdt)
    pv = gap_rate(v0_pred, xd, xa, fc, c2, gdt, alpha_m, rail)
    q, iqk, cs_k = _row(B, ROW.q), _row(B, ROW.inv_q_kappa), _row(B, ROW.cs_k)
    g1, g2 = _row(B, ROW.g1), _row(B, ROW.g2)
    s, fc_new, _ = contact(p, pv, q, iqk, cs_k, g1, g2)
    _set_row(B, ROW.rail, rail)
    _set_row(B, ROW.d_x, ZEROS)
    _set_row(B, ROW.d_v, ZEROS)
    _set_row(B, ROW.stick, ZEROS)
    if _any(_row(B, ROW.F_r)):
        _set_row(B, ROW.p, p)
        _set_row(B, ROW.pv, pv)
        _set_row(B, ROW.u0_pred, u0_pred)
        _set_row(B, ROW.v0_pred, v0_pred)
        _set_row(B, ROW.gap, s)
        _set_row(B, ROW.fc_new, fc_new)
        friction_pass(B)
        p, pv, s, fc_new = _row(B, ROW.p), _row(B, ROW.pv), _row(B, ROW.gap), _row(B, ROW.fc_new)
    _set_row(B, ROW.v0_pred, v0_pred)
    return p, pv, s, fc_new


@njit(inline="always")
def _tip_a(B):
    """The tip's acceleration a₀ of every lane."""
    return load(B, N_HEADER * LANES + NODE.a * LANES)
