"""The batched kernel's contact solve (``kernels.lanes.block``, :func:`lane_contact`), its friction
pass of the lanes with rail friction and the tangent lanes' contacts on their base lanes'
branches (numerics §9, §14), lane by lane, with the single-run kernel's own functions."""

from kernels.jit import njit
from kernels.lanes import vector as lanes
from kernels.lanes.layout import LANES, N_HEADER, NODE, ROW, lane, lane_constants, set_lane
from kernels.lanes.vector import lanewise, load, store
from kernels.step import events, hht, rail

gap_monolithic, contact = lanewise(hht.gap_monolithic), lanewise(hht.contact_branch, outputs=3)
gap_paper = lanewise(hht.gap_paper)
rail_acceleration, tip_rate = lanewise(hht.rail_acceleration), lanewise(hht.tip_rate)
gap_rate = lanewise(hht.gap_rate)
held_at_rest, elastic_contact = lanewise(rail.held_at_rest), lanewise(rail.elastic_contact, 2)
friction_lanes = lanewise(rail.friction_lanes)
slipping, resting = lanewise(rail.slipping), lanewise(rail.resting)
against_motion, keeps_sliding = lanewise(rail.against_motion), lanewise(rail.keeps_sliding)
slip, slip_velocity = lanewise(rail.slip, outputs=5), lanewise(rail.slip_velocity)
minus, plus, kept = lanewise(lanes.minus), lanewise(lanes.plus), lanewise(events.kept)
ZEROS = (0.0,) * LANES


@njit(nogil=True, cache=True)
def tangent_contacts(B):
    """On tangent lanes, the contact of hht.tangent_step: the derivative on the branch its
    base lane's contact took this step (its ``p``, ``pv``, ``stick`` and ``hold`` rows),
    from the lane's own predictors; a stuck base holds the lane's δx (numerics §14)."""
    for l in range(LANES):
        if lane(B, ROW.tangent, l) == 0.0:
            continue
        base = int(lane(B, ROW.follow, l))
        cs_k, g1, g2 = lane(B, ROW.cs_k, l), lane(B, ROW.g1, l), lane(B, ROW.g2, l)
        if lane(B, ROW.stick, base) != 0.0:  # the lane's stick row is 0 until set here
            dx_st = lane(B, ROW.x, l) + lane(B, ROW.hold, base) * lane(B, ROW.xd, l)
            ds, dfc = hht.tangent_contact(
                lane(B, ROW.p, base), lane(B, ROW.pv, base), lane(B, ROW.u0_pred, l) - dx_st,
                lane(B, ROW.v0_pred, l), lane(B, ROW.q_b, l), lane(B, ROW.inv_qb_kappa, l),
                cs_k, g1, g2,
            )  # fmt: skip
            set_lane(B, ROW.stick, l, 1.0)
            set_lane(B, ROW.x_stick, l, dx_st)
        else:
            ds, dfc = hht.tangent_contact(
                lane(B, ROW.p, base), lane(B, ROW.pv, base), lane(B, ROW.p, l),
                lane(B, ROW.pv, l), lane(B, ROW.q, l), lane(B, ROW.inv_q_kappa, l), cs_k, g1,
                g2,
            )  # fmt: skip
        set_lane(B, ROW.gap, l, ds)
        set_lane(B, ROW.fc_new, l, dfc)


@njit(nogil=True, cache=True)
def friction_pass(B):
    """hht.friction on each lane with F_r > 0 that is not a tangent lane and not already
    held at rest or slipping on (``rail.held_at_rest``, ``rail.keeps_sliding``: row
    ``taken``), lane by lane (the single-run kernel's own function): from the rows the
    plain contact solve wrote (p, pv, u0_pred, v0_pred, rail, gap, fc_new), into them and
    rows d_x, d_v, stick, x_stick, hold (numerics §14)."""
    for l in range(LANES):
        F_r = lane(B, ROW.F_r, l)
        if F_r <= 0.0 or lane(B, ROW.tangent, l) != 0.0 or lane(B, ROW.taken, l) != 0.0:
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
    """Header row ``row`` of all lanes, as an 8-tuple (kernels.lanes.layout)."""
    return load(B, row * LANES)


@njit(inline="always")
def _set_row(B, row, x):
    store(B, row * LANES, x)


@njit(inline="always")
def put_contact(B, p, pv, u0_pred, s, fc_new):
    """The contact solve's (p, pv, u0_pred, s, fc_new) of every lane into their rows, where a
    lane-by-lane pass (:func:`friction_pass`, :func:`tangent_contacts`) reads them."""
    _set_row(B, ROW.p, p)
    _set_row(B, ROW.pv, pv)
    _set_row(B, ROW.u0_pred, u0_pred)
    _set_row(B, ROW.gap, s)
    _set_row(B, ROW.fc_new, fc_new)


@njit(inline="always")
def _any(flags):
    """True if any lane's flag is non-zero."""
    f = flags
    return (f[0] + f[1] + f[2] + f[3]) + (f[4] + f[5] + f[6] + f[7]) != 0.0


@njit(inline="always")
def lane_contact(B, u0_pred, z0, rail_terms):
    """The monolithic contact solve of every lane (hht.predict, hht.solve_contact) from the
    tip's predictor ``u0_pred`` and ẑ₀ ``z0``: returns (p, pv, s, fc_new) of the branch
    taken, the rail's forces and the friction's stick into rows ``rail``, ``d_x``, ``d_v``,
    ``stick``, ``x_stick``, ``hold`` and the tip's rate into ``v0_pred`` (numerics §14). The
    friction's stage runs only where some lane has F_r > 0, :func:`friction_pass` only for
    the lanes its vector cases leave. ``rail_terms`` None (no lane of the chunk has one):
    the paper's contact alone, with none of those rows (pv is then 0, and unused)."""
    x, xd, xa, fc = _row(B, ROW.x), _row(B, ROW.xd), _row(B, ROW.xa), _row(B, ROW.fc)
    dt, c1, c2 = _row(B, ROW.dt), _row(B, ROW.c1), _row(B, ROW.c2)
    bdt2, gdt, opa = _row(B, ROW.bdt2), _row(B, ROW.gdt), _row(B, ROW.opa)
    inv_m, alpha_m = _row(B, ROW.inv_m), _row(B, ROW.alpha_m)
    if rail_terms is None:
        p = gap_paper(u0_pred, x, xd, xa, fc, dt, c1, bdt2, alpha_m)
        s, fc_new = elastic_contact(
            p, _row(B, ROW.q), _row(B, ROW.inv_q_kappa), _row(B, ROW.g1), _row(B, ROW.g2)
        )
        return p, ZEROS, s, fc_new
    # each term's work only in the blocks where some lane has it (0 where none has: the
    # rail's acceleration is then ±0 on every lane, and p − 0 = p)
    c_r, k_r, F_r = _row(B, ROW.c_r), _row(B, ROW.k_r), _row(B, ROW.F_r)
    q, iqk, cs_k = _row(B, ROW.q), _row(B, ROW.inv_q_kappa), _row(B, ROW.cs_k)
    rail = ZEROS
    if _any(plus(c_r, k_r)):
        rail = rail_acceleration(x, xd, xa, dt, c1, c2, opa, _row(B, ROW.alpha), c_r, k_r, inv_m)
    p = gap_monolithic(u0_pred, x, xd, xa, fc, dt, c1, bdt2, alpha_m, rail)
    v0_pred = pv = ZEROS  # the gap's rate: for damped stops and friction alone
    if _any(plus(cs_k, F_r)):
        v0_pred = tip_rate(load(B, N_HEADER * LANES + NODE.v * LANES), _tip_a(B), z0, c2, gdt)
        pv = gap_rate(v0_pred, xd, xa, fc, c2, gdt, alpha_m, rail)
    if _any(F_r):  # block._second_pass adds the friction's impulse or holds the slider
        return _friction_stage(B, u0_pred, v0_pred, rail, p, pv)
    if _any(cs_k):
        s, fc_new, _ = contact(p, pv, q, iqk, cs_k, _row(B, ROW.g1), _row(B, ROW.g2))
    else:
        s, fc_new = elastic_contact(p, q, iqk, _row(B, ROW.g1), _row(B, ROW.g2))
    _set_row(B, ROW.v0_pred, v0_pred)
    _set_row(B, ROW.rail, rail)
    _set_row(B, ROW.stick, ZEROS)  # a refilled lane's stick row, for tangent_contacts
    return p, pv, s, fc_new


@njit(inline="always")
def _friction_stage(B, u0_pred, v0_pred, rail, p, pv):
    """:func:`lane_contact` where some lane has F_r > 0, from the plain contact equation's
    ``p``, ``pv``: returns (p, pv, s, fc_new) with the friction's cases taken.

    A slip that keeps its direction (hht.friction's first case) and a slider at rest that
    stays stuck, in contact or not (most friction lane-steps of a sweep with a larger F_r),
    take hht.friction's own values in vector form; the other lanes go lane by lane
    (:func:`friction_pass`). Each lane needs one contact solve: the slip's, the held
    slider's (the beam's compliance q_b) or the plain one, so the three share one solve of
    inputs chosen per lane (the solve is lane by lane in its arithmetic: bitwise each
    lane's own solve)."""
    x, xd, xa, fc = _row(B, ROW.x), _row(B, ROW.xd), _row(B, ROW.xa), _row(B, ROW.fc)
    dt, c2 = _row(B, ROW.dt), _row(B, ROW.c2)
    bdt2, gdt, opa = _row(B, ROW.bdt2), _row(B, ROW.gdt), _row(B, ROW.opa)
    inv_m, alpha_m = _row(B, ROW.inv_m), _row(B, ROW.alpha_m)
    c_r, k_r, F_r = _row(B, ROW.c_r), _row(B, ROW.k_r), _row(B, ROW.F_r)
    q, iqk, cs_k = _row(B, ROW.q), _row(B, ROW.inv_q_kappa), _row(B, ROW.cs_k)
    tangent = _row(B, ROW.tangent)
    moving, rest = slipping(F_r, xd, tangent), resting(F_r, xd, tangent)  # exclusive
    any_moving, any_rest = _any(moving), _any(rest)
    p_in, pv_in, q_in, iqk_in = p, pv, q, iqk
    dx1 = dv1 = ZEROS
    r1 = rail
    if any_moving:
        f_a = against_motion(F_r, xd)
        dx1, dv1, r1, p1, pv1 = slip(
            f_a, f_a, ZEROS, _row(B, ROW.inv_mass), dt, rail, c_r, k_r, opa, inv_m, p, pv,
            bdt2, gdt,
        )  # fmt: skip
        p_in, pv_in = kept(moving, p1, p_in), kept(moving, pv1, pv_in)
    if any_rest:
        p_in, pv_in = kept(rest, minus(u0_pred, x), p_in), kept(rest, v0_pred, pv_in)
        q_in = kept(rest, _row(B, ROW.q_b), q_in)
        iqk_in = kept(rest, _row(B, ROW.inv_qb_kappa), iqk_in)
    g1, g2 = _row(B, ROW.g1), _row(B, ROW.g2)
    if _any(cs_k):
        s, fc_new, _ = contact(p_in, pv_in, q_in, iqk_in, cs_k, g1, g2)
    else:
        s, fc_new = elastic_contact(p_in, q_in, iqk_in, g1, g2)
    sliding = held = ZEROS
    if any_moving:
        v1 = slip_velocity(xd, c2, xa, dv1, gdt, opa, fc_new, inv_m, alpha_m, fc, r1)
        sliding = keeps_sliding(F_r, xd, v1, tangent)
    if any_rest:
        held = held_at_rest(F_r, k_r, x, xd, fc_new, tangent)
    taken = plus(held, sliding)
    p, pv = kept(taken, p_in, p), kept(taken, pv_in, pv)
    _set_row(B, ROW.v0_pred, v0_pred)
    _set_row(B, ROW.rail, kept(sliding, r1, rail))
    _set_row(B, ROW.d_x, kept(sliding, dx1, ZEROS))
    _set_row(B, ROW.d_v, kept(sliding, dv1, ZEROS))
    _set_row(B, ROW.stick, held)
    _set_row(B, ROW.x_stick, x)
    _set_row(B, ROW.hold, ZEROS)
    if _any(friction_lanes(F_r, taken, tangent)):  # the others, from the plain p and pv
        put_contact(B, p, pv, u0_pred, s, fc_new)
        _set_row(B, ROW.taken, taken)
        friction_pass(B)
        p, pv = _row(B, ROW.p), _row(B, ROW.pv)
        s, fc_new = _row(B, ROW.gap), _row(B, ROW.fc_new)
    return p, pv, s, fc_new


@njit(inline="always")
def _tip_a(B):
    """The tip's acceleration a₀ of every lane."""
    return load(B, N_HEADER * LANES + NODE.a * LANES)
